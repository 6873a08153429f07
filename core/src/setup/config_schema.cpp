#include "config_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <numbers>
#include <tuple>

#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo::config_detail {
namespace {

// The key with its one-line description.
Key doc(Key key, std::string_view text) {
  key.doc = text;
  return key;
}
// The key with what it takes said otherwise than its reader says it.
Key allowing(Key key, std::string text) {
  key.allowed = std::move(text);
  return key;
}

template <class S>
Key real_key(std::string_view name, S Config::*section, double S::*field, Range range,
             std::string_view unit) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field = read_double(n, s, range, unit);
          },
          [=](const Config& c) { return format_double((c.*section).*field); }};
  key.allowed = fmt::format("a number {}{}", range.text, unit_suffix(unit));
  return key;
}

// An optional number; the string "auto" unsets it (the default that config.hpp describes).
// `write_auto`: to_toml writes an unset value as "auto" rather than leaving the key out.
template <class S>
Key optional_real_key(std::string_view name, S Config::*section, std::optional<double> S::*field,
                      Range range, std::string_view unit, bool write_auto) {
  Key key{
      name,
      [=](Config& c, const toml::node& n, const Source& s) {
        auto& value = (c.*section).*field;
        if (n.is_number()) {
          value = read_double(n, s, range, unit);
        } else if ((n.is_string() || s.raw) && read_string(n, s) == "auto") {
          value.reset();
        } else {
          fail(s, fmt::format("expected a number {}{} or \"auto\"", range.text, unit_suffix(unit)));
        }
      },
      [=](const Config& c) -> std::optional<std::string> {
        const auto& value = (c.*section).*field;
        if (value) return format_double(*value);
        if (write_auto) return std::string("\"auto\"");
        return std::nullopt;
      }};
  key.allowed = fmt::format("a number {}{} or \"auto\"", range.text, unit_suffix(unit));
  return key;
}

template <class S>
Key integer_key(std::string_view name, S Config::*section, int S::*field, int lo) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field =
                static_cast<int>(read_integer(n, s, lo, std::numeric_limits<int>::max()));
          },
          [=](const Config& c) { return fmt::format("{}", (c.*section).*field); }};
  key.allowed = fmt::format("an integer >= {}", lo);
  return key;
}

template <class S>
Key boolean_key(std::string_view name, S Config::*section, bool S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            if (!n.is_boolean()) fail_type(n, s, "true or false");
            (c.*section).*field = *n.value<bool>();
          },
          [=](const Config& c) { return std::string((c.*section).*field ? "true" : "false"); }};
  key.allowed = "true or false";
  return key;
}

template <class S>
Key string_key(std::string_view name, S Config::*section, std::string S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field = read_string(n, s);
          },
          [=](const Config& c) { return quote((c.*section).*field); }};
  key.allowed = "a string";
  return key;
}

template <class S, class Enum, std::size_t N>
Key choice_key(std::string_view name, S Config::*section, Enum S::*field,
               const Choice<Enum> (&choices)[N]) {
  Key key{
      name,
      [=, &choices](Config& c, const toml::node& n, const Source& s) {
        (c.*section).*field = read_choice(n, s, choices);
      },
      [=, &choices](const Config& c) { return quote(choice_name((c.*section).*field, choices)); }};
  for (const auto& choice : choices)
    key.allowed += (key.allowed.empty() ? "one of " : ", ") + quote(choice.name);
  return key;
}

template <class S>
Key real_list_key(std::string_view name, S Config::*section, std::vector<double> S::*field,
                  Range range) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            (c.*section).*field =
                read_list<double>(n, s, [&](const toml::node& item, const Source& item_source) {
                  return read_double(item, item_source, range, "");
                });
          },
          [=](const Config& c) { return format_list((c.*section).*field, format_double); }};
  key.allowed = fmt::format("a list of numbers, each {}", range.text);
  return key;
}

template <class S>
Key string_list_key(std::string_view name, S Config::*section, std::vector<std::string> S::*field) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            // A --set text is one string only when it is not a TOML list.
            const Source item_source{s.subject, n.is_array() ? std::nullopt : s.raw};
            (c.*section).*field = read_list<std::string>(n, item_source, read_string);
          },
          [=](const Config& c) {
            return format_list((c.*section).*field, [](const std::string& v) { return quote(v); });
          }};
  key.allowed = "a list of strings";
  return key;
}

Key seed_key() {
  Key key{"seed",
          [](Config& c, const toml::node& n, const Source& s) {
            c.run.seed = static_cast<std::uint64_t>(
                read_integer(n, s, 0, std::numeric_limits<std::int64_t>::max()));
          },
          [](const Config& c) { return fmt::format("{}", c.run.seed); }};
  key.allowed = "an integer >= 0";
  return key;
}

Key volume_ratio_key() {
  Key key{"volume_ratio",
          [](Config& c, const toml::node& n, const Source& s) {
            if (!n.is_number() && (n.is_string() || s.raw) && read_string(n, s) == "auto")
              c.liquid.volume_ratio = kNotGiven;
            else
              c.liquid.volume_ratio = read_double(n, s, non_negative, "");
          },
          [](const Config& c) -> std::optional<std::string> {
            if (c.liquid.amount != LiquidAmount::volume_ratio) return std::nullopt;
            return format_double(c.liquid.volume_ratio);
          }};
  key.allowed = "a number >= 0 (with liquid.amount = \"volume_ratio\")";
  return key;
}

// A [study] list of strings whose every item is checked where it is written, by `check` on a
// scratch configuration (study.liquid as the key it names would be, study.variants as `--set`).
using ItemCheck = void (*)(Config&, const std::string&, const std::string&);
Key checked_item_list_key(std::string_view name, std::vector<std::string> StudyConfig::*field,
                          ItemCheck check) {
  Key key{name,
          [=](Config& c, const toml::node& n, const Source& s) {
            const Source item_source{s.subject, n.is_array() ? std::nullopt : s.raw};
            std::vector<std::string> items = read_list<std::string>(n, item_source, read_string);
            for (std::size_t i = 0; i < items.size(); ++i) {
              Config scratch;
              check(scratch, items[i],
                    items.size() > 1 ? fmt::format("{}: item {}", s.subject, i + 1) : s.subject);
            }
            c.study.*field = std::move(items);
          },
          [=](const Config& c) {
            return format_list(c.study.*field, [](const std::string& v) { return quote(v); });
          }};
  key.allowed = "a list of strings, each checked as the key it sets";
  return key;
}

// Added after studies were run: left out of to_toml at its default (Key::omitted_at_default).
Key spring_safety_key() {
  Key key = real_key("spring_safety", &Config::run, &RunConfig::spring_safety,
                     Range{0.0, 0.5, true, false, "in (0, 0.5]"}, "");
  key.omitted_at_default = true;
  return key;
}

// A law's name, one of List's (laws/law_list.hpp: capillary.law, contact.damping, contact.normal,
// contact.tangential). Added after studies were run, so left out of to_toml at its default.
template <class List, class S>
Key law_key(std::string_view name, S Config::*section, std::string S::*field) {
  std::string allowed;
  for (const std::string& law : law_names<List>())
    allowed += (allowed.empty() ? "" : ", ") + quote(law);
  Key key{
      name,
      [=](Config& c, const toml::node& n, const Source& s) {
        const std::string law = read_string(n, s);
        if (law_index<List>(law) == std::tuple_size_v<List>)
          fail(s, fmt::format("must be one of {}", allowed));
        (c.*section).*field = law;
      },
      [=](const Config& c) -> std::optional<std::string> { return quote((c.*section).*field); }};
  key.allowed = "one of " + allowed;
  key.omitted_at_default = true;
  return key;
}

// Added after studies were run: left out of to_toml at its default, so that the records
// (inputs.toml) of finished runs still match.
Key omitted_at_default(Key key) {
  key.omitted_at_default = true;
  return key;
}

// A key that every run's records (inputs.toml) have held since before its values were laws.
Key recorded_at_default(Key key) {
  key.omitted_at_default = false;
  return key;
}

// A parameter that a law declares in its own file (laws/law_parameter.hpp), its key with the
// default, range, unit and line of doc written there.
Key law_parameter_key(const LawParameter& p) {
  const Range range{p.lo, p.hi, p.lo_open, p.hi_open, p.allowed};
  Key key{p.key,
          [&p, range](Config& c, const toml::node& n, const Source& s) {
            c.law_parameters.set(p, read_double(n, s, range, p.unit));
          },
          [&p](const Config& c) -> std::optional<std::string> {
            return format_double(c.law_parameters[p]);
          }};
  key.omitted_at_default = !p.recorded_at_default;
  key.allowed = fmt::format("a number {}{}", p.allowed, unit_suffix(p.unit));
  key.doc = p.doc;
  return key;
}

// The sections of the schema, each followed by the laws' parameters that belong to it (but for
// one the schema places itself, by law_parameter_key, where records have always had it).
std::vector<Section> with_law_parameters(std::vector<Section> sections) {
  for (const LawParameter* p : law_parameters()) {
    const auto section = std::find_if(sections.begin(), sections.end(),
                                      [&](const Section& s) { return s.name == p->section; });
    if (section == sections.end()) std::abort();  // a law's key in no section: a programming error
    const bool placed = std::any_of(section->keys.begin(), section->keys.end(),
                                    [&](const Key& k) { return k.name == p->key; });
    if (!placed) section->keys.push_back(law_parameter_key(*p));
  }
  return sections;
}

std::vector<Section> make_schema() {
  using C = Config;
  constexpr double half_pi = std::numbers::pi / 2;
  return {
      {"particles",
       {doc(real_key("d_max", &C::particles, &ParticlesConfig::d_max, positive, "m"),
            "largest particle diameter d_max (Table 1: 10 µm)"),
        doc(real_key("size_ratio", &C::particles, &ParticlesConfig::size_ratio, at_least_one, ""),
            "d_max / d_min; diameters uniform in volume fraction between them "
            "([model](model.md#packing))"),
        doc(real_key("density", &C::particles, &ParticlesConfig::density, positive, "kg/m^3"),
            "solid density")}},
      {"contact",
       {doc(real_key("k_n", &C::contact, &ContactConfig::k_n, positive, "N/m"),
            "normal stiffness of the linear spring (eq. 1)"),
        doc(real_key("k_t", &C::contact, &ContactConfig::k_t, positive, "N/m"),
            "tangential stiffness (eq. 5)"),
        doc(real_key("gamma_n", &C::contact, &ContactConfig::gamma_n, non_negative, "N s/m"),
            "normal dashpot while in contact (its use depends on contact.damping)"),
        doc(real_key("gamma_t", &C::contact, &ContactConfig::gamma_t, non_negative, "N s/m"),
            "tangential dashpot (its use depends on contact.damping)"),
        doc(real_key("friction", &C::contact, &ContactConfig::friction, non_negative, ""),
            "Coulomb friction mu between particles"),
        doc(recorded_at_default(
                law_key<DampingLaws>("damping", &C::contact, &ContactConfig::damping)),
            "the dashpots: Table 1's gamma, 2 zeta sqrt(k m*), or gamma capped there "
            "([model](model.md#time-step-and-stability)); "
            "under Hertz or Mindlin k is their stiffness at an overlap of 1 % of R*"),
        // zeta, the damping laws' own (laws/damping.hpp), where it stood before laws owned it:
        // the stage records of runs under Hertz (contact.normal written) keep matching.
        law_parameter_key(kDampingRatio),
        doc(law_key<NormalLaws>("normal", &C::contact, &ContactConfig::normal),
            "the normal elastic force: the paper's linear spring k_n, or Hertz's (E, nu; "
            "[model](model.md#other-laws-beside-the-papers))"),
        doc(law_key<TangentialLaws>("tangential", &C::contact, &ContactConfig::tangential),
            "the tangential stiffness: the paper's constant k_t, or Mindlin's 8 G* a")}},
      {"capillary",
       {doc(law_key<BridgeLaws>("law", &C::capillary, &CapillaryConfig::law),
            "the capillary bridge's force law: the paper's (eq. 2-4) or Willett et al.'s"),
        doc(optional_real_key("kappa", &C::capillary, &CapillaryConfig::kappa, non_negative, "N/m",
                              false),
            "prefactor of the paper's bridge force in contact, -kappa sqrt(R_i R_j); \"auto\": "
            "2 pi gamma_s cos(theta)"),
        doc(real_key("surface_tension", &C::capillary, &CapillaryConfig::surface_tension,
                     non_negative, "N/m"),
            "gamma_s: sets sigma_c = gamma_s / <R>, kappa's default and Willett's force"),
        doc(real_key("contact_angle", &C::capillary, &CapillaryConfig::contact_angle,
                     Range{0.0, half_pi, false, true, "in [0, pi/2)"}, "rad"),
            "theta: the rupture distance (eq. 3) and cos(theta) of the force")}},
      {"liquid",
       {doc(choice_key("amount", &C::liquid, &LiquidConfig::amount, amount_choices),
            "how the total liquid V_L is given ([model](model.md#how-much-liquid))"),
        doc(volume_ratio_key(), "V_L over the granule's solid volume"),
        doc(optional_real_key("debonding_distance", &C::liquid, &LiquidConfig::debonding_distance,
                              debonding_range, "a fraction of d_max", false),
            "the uniform rule's rupture distance at activation (with liquid.amount = "
            "\"debonding_distance\")"),
        doc(choice_key("mode", &C::liquid, &LiquidConfig::mode, liquid_choices),
            "how the liquid is shared out: homogeneously every update, or kept by the bonds"),
        doc(integer_key("update_every", &C::liquid, &LiquidConfig::update_every, 1),
            "steps between liquid updates")}},
      {"measure",
       {doc(
           choice_key("mean_radius", &C::measure, &MeasureConfig::mean_radius, mean_radius_choices),
           "the mean radius <R> of sigma_c = gamma_s / <R> in peak_stress_ratio "
           "([model](model.md#reference-stress))")}},
      {"pack",
       {doc(integer_key("particles", &C::pack, &PackConfig::particles, 2),
            "particles in the packing box"),
        doc(real_key("friction", &C::pack, &PackConfig::friction, non_negative, ""),
            "particle friction while compacting"),
        doc(real_key("pressure", &C::pack, &PackConfig::pressure, positive, "Pa"),
            "confining pressure the box's servo reaches"),
        doc(real_key("packing_fraction_start", &C::pack, &PackConfig::packing_fraction_start,
                     Range{0.0, 0.5, true, false, "in (0, 0.5]"}, ""),
            "packing fraction of the random placement")}},
      {"granule",
       {doc(integer_key("particles", &C::granule, &GranuleConfig::particles, 1),
            "whole particles in the granule cut from the packing")}},
      {"compress",
       {doc(optional_real_key("platen_speed", &C::compress, &CompressConfig::platen_speed, positive,
                              "m/s", false),
            "speed of the top platen; \"auto\": from compress.inertial_number"),
        doc(real_key("inertial_number", &C::compress, &CompressConfig::inertial_number, positive,
                     ""),
            "inertial number I that sets the platen speed ([model](model.md#compression))"),
        doc(real_key("strain_max", &C::compress, &CompressConfig::strain_max,
                     Range{0.0, 1.0, true, true, "in (0, 1)"}, ""),
            "platen strain at which the test ends"),
        doc(real_key("relax_time", &C::compress, &CompressConfig::relax_time, non_negative, "s"),
            "longest relaxation of the wet granule before loading"),
        doc(integer_key("output_every", &C::compress, &CompressConfig::output_every, 1),
            "steps between rows of series.csv"),
        doc(integer_key("vtk_every", &C::compress, &CompressConfig::vtk_every, 0),
            "steps between VTK frames; 0: none"),
        doc(optional_real_key("wall_friction", &C::compress, &CompressConfig::wall_friction,
                              non_negative, "", false),
            "platen friction; \"auto\": the particle friction"),
        allowing(doc(boolean_key("wet_platens", &C::compress, &CompressConfig::wet_platens),
                     "liquid bridges to the platens (not supported: the platens are dry)"),
                 "false (true is read, then refused by agglo-compress)"),
        doc(omitted_at_default(choice_key("mass_scaling", &C::compress,
                                          &CompressConfig::mass_scaling, mass_scaling_choices)),
            "\"none\": real masses; \"damping\": the spheres whose dashpots would bind the step "
            "made just heavy enough that they do not, and dt = \"auto\" set by the springs "
            "(forces keep the real masses)")}},
      {"impact",
       {doc(omitted_at_default(
                real_key("velocity", &C::impact, &ImpactConfig::velocity, positive, "m/s")),
            "launch speed of every particle towards the wall ([model](model.md#impact-test))"),
        doc(omitted_at_default(real_key("angle", &C::impact, &ImpactConfig::angle,
                                        Range{0.0, 85.0, false, false, "in [0, 85]"}, "degrees")),
            "angle of the launch velocity from the wall's normal; 0: normal impact"),
        doc(omitted_at_default(
                optional_real_key("gap", &C::impact, &ImpactConfig::gap, positive, "m", false)),
            "distance from the granule's lowest surface to the wall at launch; \"auto\": "
            "0.5 d_max"),
        doc(omitted_at_default(optional_real_key("wall_friction", &C::impact,
                                                 &ImpactConfig::wall_friction, non_negative, "",
                                                 false)),
            "the wall's friction; \"auto\": the particle friction"),
        allowing(
            doc(omitted_at_default(boolean_key("wet_wall", &C::impact, &ImpactConfig::wet_wall)),
                "liquid bridges to the wall (not supported: the wall is dry)"),
            "false (true is read, then refused by agglo-impact)"),
        doc(omitted_at_default(optional_real_key(
                "duration_max", &C::impact, &ImpactConfig::duration_max, positive, "s", false)),
            "longest impact; \"auto\": 50 D/v"),
        doc(omitted_at_default(optional_real_key("quiet_time", &C::impact,
                                                 &ImpactConfig::quiet_time, positive, "s", false)),
            "how long nothing may change before the run ends; \"auto\": 20 D/v"),
        doc(omitted_at_default(
                integer_key("output_every", &C::impact, &ImpactConfig::output_every, 1)),
            "steps between rows of series.csv (and checks of the end)"),
        doc(omitted_at_default(integer_key("vtk_every", &C::impact, &ImpactConfig::vtk_every, 0)),
            "steps between VTK frames; 0: the launch and the end only")},
       true},
      {"run",
       {doc(optional_real_key("dt", &C::run, &RunConfig::dt, positive, "s", true),
            "time step; \"auto\": the largest the stability limits allow, at most run.dt_max"),
        doc(real_key("dt_max", &C::run, &RunConfig::dt_max, positive, "s"),
            "upper bound of run.dt = \"auto\" (Table 1's step)"),
        doc(spring_safety_key(), "c of the spring limit dt <= c sqrt(m*/k)"),
        doc(seed_key(), "random seed of the packing (and so of the granule)"),
        doc(integer_key("threads", &C::run, &RunConfig::threads, 0),
            "OpenMP threads; 0: all available"),
        doc(integer_key("checkpoint_every", &C::run, &RunConfig::checkpoint_every, 0),
            "steps between checkpoints; 0: none"),
        doc(omitted_at_default(
                choice_key("experiment", &C::run, &RunConfig::experiment, experiment_choices)),
            "what agglo-run does with the granule: crush it between platens (agglo-compress) or "
            "throw it at a wall (agglo-impact, [model](model.md#impact-test))")}},
      {"study",
       {doc(real_list_key("friction", &C::study, &StudyConfig::friction, non_negative),
            "the frictions of the grid"),
        doc(real_list_key("size_ratio", &C::study, &StudyConfig::size_ratio, at_least_one),
            "the size ratios of the grid"),
        doc(integer_key("samples", &C::study, &StudyConfig::samples, 1),
            "granules (seeds) a grid point"),
        doc(omitted_at_default(real_list_key("impact_velocity", &C::study,
                                             &StudyConfig::impact_velocity, positive)),
            "impact velocities (m/s): the points are impacts of every granule at each velocity "
            "and angle ([studies](studies.md#impact-studies)); empty with study.impact_angle set: "
            "impact.velocity"),
        doc(omitted_at_default(real_list_key("impact_angle", &C::study, &StudyConfig::impact_angle,
                                             Range{0.0, 85.0, false, false, "in [0, 85]"})),
            "impact angles (degrees from the wall's normal); empty with study.impact_velocity "
            "set: impact.angle"),
        doc(integer_key("jobs", &C::study, &StudyConfig::jobs, 0),
            "points run at once; 0: as many as the cores, the points and the memory allow"),
        doc(integer_key("threads_per_job", &C::study, &StudyConfig::threads_per_job, 0),
            "threads of each point; 0: the cores shared among the points run at once"),
        doc(checked_item_list_key("liquid", &StudyConfig::liquid, apply_liquid_amount),
            "liquid amounts to sweep, each \"volume_ratio=X\" or \"debonding_distance=X\""),
        doc(checked_item_list_key("variants", &StudyConfig::variants, apply_variant),
            "settings to compress the same granules under too, each \"section.key=value ...\"")}},
      {"slurm",
       {doc(string_key("partition", &C::slurm, &SlurmConfig::partition), "#SBATCH --partition"),
        doc(string_key("account", &C::slurm, &SlurmConfig::account), "#SBATCH --account"),
        doc(string_key("time_limit", &C::slurm, &SlurmConfig::time_limit), "#SBATCH --time"),
        doc(string_list_key("extra", &C::slurm, &SlurmConfig::extra), "further #SBATCH lines")}},
  };
}

}  // namespace

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = with_law_parameters(make_schema());
  return sections;
}

const Section* find_section(std::string_view name) {
  for (const auto& section : schema())
    if (section.name == name) return &section;
  return nullptr;
}

const Key* find_key(const Section& section, std::string_view name) {
  for (const auto& key : section.keys)
    if (key.name == name) return &key;
  return nullptr;
}

std::string known_sections() {
  std::string out;
  for (const auto& section : schema())
    out += fmt::format("{}[{}]", out.empty() ? "" : ", ", section.name);
  return out;
}

std::string unknown_key_message(const Section& section, std::string_view key) {
  std::string known;
  for (const auto& k : section.keys)
    known += fmt::format("{}{}", known.empty() ? "" : ", ", k.name);
  return fmt::format("unknown key '{}.{}' (known keys of [{}]: {})", section.name, key,
                     section.name, known);
}

std::string unknown_section_message(std::string_view name) {
  return fmt::format("unknown section [{}] (known sections: {})", name, known_sections());
}

}  // namespace agglo::config_detail
