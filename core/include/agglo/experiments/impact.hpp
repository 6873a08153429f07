#pragma once
// The impact test of docs/model.md#impact-test: a granule wetted and relaxed as before a
// compression, then every particle launched at impact.velocity, impact.angle from the normal of a
// rigid dry wall placed impact.gap below it, and run until nothing changes any more. Measures a
// series row every impact.output_every steps (and checks the end there); the energy budget is
// added up every step. Apps drive it in chunks (advance), observe it (const accessors) and
// checkpoint it (save/load), as the compression.
//
// Decisions where the protocol leaves room:
//  - Relaxed as the compression's (compress.relax_time, the same criterion), with the wall out of
//    reach; the wall then goes impact.gap below the relaxed granule's lowest surface.
//  - D is the relaxed granule's height (granule_height()), the time scale D / v.
//  - At rest means: no bond formed or broken and the kinetic energy of the fragments' internal
//    motion (each fragment's kinetic energy less that of its rigid motion, translation and
//    rotation) below 1e-4 of the incident kinetic energy, at every check for impact.quiet_time
//    (default 20 D / v) since the granule first touched the wall; the run ends then, or at
//    impact.duration_max (default 50 D / v) after launch. summary.json's "end" says which.
//  - Captured: touching the wall (h < 0) at the end; the wall is dry.
//  - Expansion: the largest distance, in the wall's plane, of a particle centre from the foot of
//    the granule's centroid at launch, over D / 2, its maximum over the series rows.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/wetting.hpp"
#include "agglo/measures/energy_budget.hpp"
#include "agglo/measures/fragments.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

// impact.duration_max and impact.quiet_time at "auto", in units of D / v (D the granule's
// diameter, v the launch speed).
inline constexpr double kImpactDurationMax = 50.0, kImpactQuietTime = 20.0;

struct ImpactRow {
  std::uint64_t step = 0;
  double time = 0;                   // since launch (s)
  double kinetic_energy = 0;         // (J)
  double wall_force_normal = 0;      // the particles' push on the wall along its normal (N)
  double wall_force_tangential = 0;  // the magnitude of the rest (N)
  std::uint64_t bonds = 0;
  std::uint64_t bonds_broken_total = 0;  // rupture events since launch
  std::uint64_t contacts = 0;            // pairs with h < 0
  std::uint64_t fragments = 0;
  double largest_fragment_mass_fraction = 0;
  double captured_mass_fraction = 0;
  double expansion = 0;                // over D / 2
  double internal_kinetic_energy = 0;  // the fragments' own motion (J)
  double energy_dissipated = 0;        // the budget's work so far, capillary included (J)
  double energy_balance_error = 0;     // relative to the incident kinetic energy
};

// Column names of the impact's series.csv, in order, and one row as CSV text.
std::string impact_series_header();
std::string impact_series_line(const ImpactRow& row);

class ImpactTest {
 public:
  enum class Phase : std::uint8_t { relax = 0, impact = 1, done = 2 };
  enum class End : std::uint8_t { running = 0, at_rest = 1, duration_max = 2 };

  // Checks the keys that need the granule (InputError), places the wall, activates the liquid.
  ImpactTest(const Config& config, ParticleStore granule);

  // Runs at most `steps` steps; returns early (false) at launch, so observers see the state at
  // launch; true once done.
  bool advance(std::uint64_t steps);

  Phase phase() const { return phase_; }
  End end() const { return end_; }
  const Simulation& simulation() const { return *sim_; }
  const std::vector<ImpactRow>& series() const { return series_; }
  ImpactRow measure() const;
  // The fragments now.
  Fragments fragments() const;
  // Time since launch over the longest the impact may take (0 before launch).
  double progress() const;
  double time_since_launch() const;

  double diameter() const { return diameter_; }
  double incident_energy() const { return incident_energy_; }
  const StabilityLimits& stability() const { return limits_; }
  const Config& config() const { return config_; }
  void add_wall_seconds(double seconds) { wall_seconds_ += seconds; }
  double wall_seconds() const { return wall_seconds_; }

  // run.json's protocol record, summary.json and fragments.csv.
  nlohmann::json protocol_json() const;
  nlohmann::json summary_json() const;
  std::string fragments_csv() const;

  std::string save() const;
  static std::unique_ptr<ImpactTest> load(const std::string& payload, const std::string& origin);

 private:
  ImpactTest() = default;
  void launch();
  void record_row();
  std::vector<std::uint64_t> bond_keys() const;
  std::vector<std::uint8_t> captured() const;
  double balance_error() const;

  Config config_;
  std::unique_ptr<Simulation> sim_;
  StabilityLimits limits_;
  Wetting wetting_;
  Phase phase_ = Phase::relax;
  End end_ = End::running;
  bool relaxed_ = false;
  bool hit_ = false;  // the granule has touched the wall
  std::size_t wall_ = 0;
  double mean_radius_ = 0, relax_energy_ = 0, wall_seconds_ = 0;
  std::uint64_t relax_steps_max_ = 0, launch_step_ = 0;
  // Set at launch.
  double diameter_ = 0, incident_energy_ = 0, duration_ = 0, quiet_time_ = 0;
  double centre_x_ = 0, centre_y_ = 0, expansion_max_ = 0, quiet_since_ = 0;
  std::uint64_t broken_at_launch_ = 0, events_seen_ = 0;
  StoredEnergy at_launch_;
  std::vector<std::uint64_t> initial_bonds_;  // pair keys, ascending
  EnergyBudget budget_;
  std::vector<ImpactRow> series_;
};

}  // namespace agglo
