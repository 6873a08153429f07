#pragma once
// Typed parameters of a run (docs/config.md), loaded from TOML files and `--set` overrides, every
// key validated: an unknown key, a wrong type or a value out of range is an InputError that names
// the key, the value and what is allowed. Units are SI throughout.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agglo/laws/law_parameter.hpp"

namespace agglo {

// The spring limit dt <= 0.1 sqrt(m*/k) (docs/model.md#time-step-and-stability): 31 steps a contact
// duration (run.spring_safety).
inline constexpr double kDefaultSpringSafety = 0.1;

enum class LiquidMode { uniform, local };
enum class LiquidAmount { volume_ratio, debonding_distance };
enum class MeanRadius { number, volume };
// compress.mass_scaling: real masses (the paper's), or the spheres whose dashpots would bind the
// step made just heavy enough that they do not (stability.hpp).
enum class MassScaling { none, damping };
// run.experiment: what agglo-run does with the granule it cut.
enum class Experiment { compression, impact };

struct ParticlesConfig {
  double d_max = 10e-6;     // largest diameter (m), > 0
  double size_ratio = 1.0;  // d_max / d_min, >= 1
  double density = 2600.0;  // solid density (kg/m^3), > 0
  bool operator==(const ParticlesConfig&) const = default;
};

struct ContactConfig {
  double k_n = 1000.0;    // normal stiffness (N/m), > 0
  double k_t = 800.0;     // tangential stiffness (N/m), > 0
  double gamma_n = 5e-5;  // normal damping coefficient (N s/m), >= 0
  double gamma_t = 5e-5;  // tangential damping coefficient (N s/m), >= 0
  double friction = 0.4;  // Coulomb friction coefficient mu, >= 0
  // The dashpots, a name of laws/damping_laws.hpp's list. "capped" is Table 1's gamma wherever it
  // is within critical damping (the same bits as "viscous" there) and the cap elsewhere, so that
  // the light spheres of a size ratio above 1 do not set a step many times smaller.
  std::string damping = "capped";
  std::string normal = "linear";      // the normal law, a name of laws/contact_laws.hpp's list
  std::string tangential = "linear";  // the tangential law, likewise
  bool operator==(const ContactConfig&) const = default;
};

struct CapillaryConfig {
  std::string law = "richefeu";  // the bridge law, a name of laws/bridge_laws.hpp's list
  std::optional<double> kappa;   // capillary prefactor (N/m), >= 0; default 2 pi gamma_s cos(theta)
  double surface_tension = 0.072;  // gamma_s (N/m), >= 0
  double contact_angle = 0.0;      // theta (rad), in [0, pi/2)
  double kappa_value() const;      // kappa if set, else 2 pi gamma_s cos(theta)
  bool operator==(const CapillaryConfig&) const = default;
};

// How much liquid a granule holds (docs/model.md#how-much-liquid): a ratio to its solid volume, or
// the debonding distance the uniform rule has at activation. Exactly one of the two keys is given;
// load_config refuses both, and a debonding distance without liquid.amount = "debonding_distance".
struct LiquidConfig {
  LiquidAmount amount = LiquidAmount::volume_ratio;
  double volume_ratio = 0.018;  // total liquid / solid volume, >= 0 (amount = volume_ratio)
  // h_max at activation as a fraction of d_max, in (0, 1) (amount = debonding_distance)
  std::optional<double> debonding_distance;
  LiquidMode mode = LiquidMode::uniform;
  int update_every = 1;  // steps between redistributions, >= 1
  bool operator==(const LiquidConfig&) const = default;
};

// Which mean radius <R> sets sigma_c = gamma_s / <R> in peak_stress_ratio and stress_ratio
// (docs/model.md#reference-stress); both are always reported. The loading speed (the inertial
// number) uses the number mean whichever is chosen, so the choice changes no run, only how its
// stress is normalised.
struct MeasureConfig {
  MeanRadius mean_radius = MeanRadius::number;
  bool operator==(const MeasureConfig&) const = default;
};

struct PackConfig {
  int particles = 26000;                // particles in the packing box, >= 2 (see paper.toml)
  double friction = 0.0;                // particle friction while compacting, >= 0
  double pressure = 1e4;                // target confining pressure (Pa), > 0
  double packing_fraction_start = 0.3;  // of the random placement, in (0, 0.5]
  bool operator==(const PackConfig&) const = default;
};

struct GranuleConfig {
  int particles = 5000;  // whole particles in the granule, >= 1
  bool operator==(const GranuleConfig&) const = default;
};

struct CompressConfig {
  std::optional<double> platen_speed;   // top platen speed (m/s), > 0; default from inertial_number
  double inertial_number = 1e-3;        // target I, > 0 (used when platen_speed is unset)
  double strain_max = 0.3;              // final strain, in (0, 1)
  double relax_time = 2e-5;             // longest relaxation before loading (s), >= 0
  int output_every = 1000;              // steps between series rows, >= 1
  int vtk_every = 0;                    // steps between VTK frames, 0 = none, >= 0
  std::optional<double> wall_friction;  // platen friction, >= 0; default the particle friction
  bool wet_platens = false;
  MassScaling mass_scaling = MassScaling::none;
  bool operator==(const CompressConfig&) const = default;
};

// The impact test (docs/model.md#impact-test): the relaxed granule launched at a rigid wall.
struct ImpactConfig {
  double velocity = 1.0;  // launch speed of every particle (m/s), > 0
  double angle = 0.0;     // from the wall's normal (degrees), in [0, 85]; tangential part along +x
  std::optional<double> gap;            // wall below the lowest surface (m), > 0; default 0.5 d_max
  std::optional<double> wall_friction;  // the wall's friction, >= 0; default contact.friction
  bool wet_wall = false;                // liquid bridges to the wall (read, then refused)
  std::optional<double> duration_max;   // longest impact (s), > 0; default 50 D / v
  std::optional<double> quiet_time;     // at rest this long ends the run (s), > 0; default 20 D / v
  int output_every = 1000;              // steps between series rows, >= 1
  int vtk_every = 0;                    // steps between VTK frames, 0 = first and last only
  bool operator==(const ImpactConfig&) const = default;
};

struct RunConfig {
  std::optional<double> dt;  // time step (s), > 0; unset means "auto"
  double dt_max = 1e-9;      // upper bound of dt = "auto" (s), > 0
  // c of the spring limit dt <= c sqrt(m*/k) (docs/model.md#time-step-and-stability), in (0, 0.5]:
  // pi/c steps a contact.
  double spring_safety = kDefaultSpringSafety;
  std::uint64_t seed = 1;                           // random seed, >= 0
  int threads = 0;                                  // OpenMP threads, 0 = all available, >= 0
  int checkpoint_every = 100000;                    // steps between checkpoints, 0 = none, >= 0
  Experiment experiment = Experiment::compression;  // agglo-run's last stage
  bool operator==(const RunConfig&) const = default;
};

struct StudyConfig {
  std::vector<double> friction;    // each >= 0
  std::vector<double> size_ratio;  // each >= 1
  int samples = 1;                 // >= 1
  // Impact velocities (m/s, each > 0) and angles (degrees, each in [0, 85]): when either is given
  // the points are impacts (run.experiment = "impact") of every granule at each pair, the other
  // list taking impact.velocity or impact.angle when empty.
  std::vector<double> impact_velocity, impact_angle;
  int jobs = 0;             // concurrent points, >= 0; 0: from the machine (study/share)
  int threads_per_job = 0;  // >= 0; 0: from the machine
  // Liquid amounts to sweep, each "volume_ratio=X" or "debonding_distance=X" (empty: the
  // configured [liquid] only); every amount shares its (size ratio, sample)'s packing and granule.
  std::vector<std::string> liquid;
  // Settings to compress the same granules under besides the configuration itself (a
  // convergence study), each "section.key=value" or several such separated by spaces; only keys
  // of the compression (no particles, pack, granule, liquid amount, friction or seed).
  std::vector<std::string> variants;
  bool operator==(const StudyConfig&) const = default;
};

// [study] as a configuration that runs no study writes it (a study's point, a stage's inputs): no
// grid, one point at a time on one thread. These are the values such records have always held, so
// their text still compares equal (jobs and threads_per_job now default to 0, "from the machine").
inline StudyConfig no_study() {
  StudyConfig s;
  s.jobs = 1;
  s.threads_per_job = 1;
  return s;
}

struct SlurmConfig {
  std::string partition;
  std::string account;
  std::string time_limit;
  std::vector<std::string> extra;  // extra "#SBATCH ..." lines
  bool operator==(const SlurmConfig&) const = default;
};

struct Config {
  ParticlesConfig particles;
  ContactConfig contact;
  CapillaryConfig capillary;
  LiquidConfig liquid;
  MeasureConfig measure;
  PackConfig pack;
  GranuleConfig granule;
  CompressConfig compress;
  ImpactConfig impact;
  RunConfig run;
  StudyConfig study;
  SlurmConfig slurm;
  // The parameters the laws own (laws/law_parameter.hpp), keys of [contact] and [capillary]:
  // contact.youngs_modulus and contact.poisson_ratio (Hertz, Mindlin), capillary.lambda_prefactor
  // (the paper's bridge), capillary.viscosity (the bridges' lubrication), each declared with its
  // default and range in its law's file.
  LawParameterValues law_parameters;
  bool operator==(const Config&) const = default;
};

// Loads the files in order (later wins), then applies each `section.key=value` override (later
// wins, and overrides win over files). Values of overrides are read as TOML values
// (`run.dt=2e-10`, `liquid.mode="local"`, `study.friction=[0,0.5]`); a bare word that is not a TOML
// value is taken as a string (`liquid.mode=local`). Throws InputError naming the file and line,
// or the key, on any problem.
//
// Typing rules: an integer is accepted where a number is expected; a floating-point value is
// never accepted where an integer is expected, even when integral (`particles = 5000.0` is an
// error). nan and inf are refused. The optional numbers (run.dt, capillary.kappa,
// compress.platen_speed, compress.wall_friction) take the string "auto" for "unset: use the
// default this header describes". A list key also takes a single value, as a list of one.
// Every value is checked where it is written, so a bad value in an early file is an error even if
// a later file or override would replace it.
Config load_config(const std::vector<std::string>& files,
                   const std::vector<std::string>& overrides);

// Parses one TOML document held in a string; `origin` names it in error messages.
Config parse_config(const std::string& toml_text, const std::string& origin);

// The resolved configuration as TOML text (every key, defaults filled in): recorded in run.json,
// and loadable again by load_config to the same Config.
std::string to_toml(const Config& config);

// Whether two texts of to_toml (a stage's record, inputs.toml, against the present inputs) say
// the same, their heading comment aside: its wording has changed over versions, the keys have
// not.
bool same_configuration_text(const std::string& a, const std::string& b);

std::string to_string(LiquidMode mode);
std::string to_string(LiquidAmount amount);
std::string to_string(MeanRadius mean);
std::string to_string(MassScaling scaling);
std::string to_string(Experiment experiment);

// Sets cfg.liquid from one item of study.liquid ("volume_ratio=0.018",
// "debonding_distance=0.1"), checked as the keys themselves are; throws InputError naming
// `subject` and what is allowed.
void apply_liquid_amount(Config& config, const std::string& item, const std::string& subject);

// The overrides of one item of study.variants ("run.spring_safety=0.05",
// "contact.damping_ratio=0.2 run.spring_safety=0.2"), each split at its first '=' and read as
// `--set` reads it; throws InputError naming `subject` for a malformed item, an unknown key or a
// key a variant may not change (see StudyConfig::variants).
std::vector<std::pair<std::string, std::string>> variant_overrides(const std::string& item,
                                                                   const std::string& subject);
void apply_variant(Config& config, const std::string& item, const std::string& subject);

// Every section and key as Markdown tables (default, allowed values, one line of what it is):
// docs/config.md, which `agglo-run --config-reference` prints.
std::string config_reference();

// The value of "section.key" as to_toml writes it (any default included); nullopt for an unknown
// key or an unset optional one.
std::optional<std::string> setting_text(const Config& config, const std::string& key);

}  // namespace agglo
