#pragma once
// The diametrical compression test of docs/model.md#compression and #measures: a granule between
// two planar platens, liquid activated, relaxed until at rest, then the top platen driven down at
// constant speed to compress.strain_max while the bottom one stays. Measures one series row every
// compress.output_every steps. Apps drive it in chunks (advance), observe it (const accessors) and
// checkpoint it (save/load), so the protocol lives here once.
//
// Decisions where the paper is silent:
//  - Relaxed means: mean kinetic energy per particle below 1e-4 of the elastic energy of a
//    cohesive contact at rest, (kappa <R>)^2 / (2 k_n) for the paper's spring (the normal law's
//    energy_at_force() of kappa <R> between two spheres of <R>), checked every 100 steps;
//    relaxation stops at compress.relax_time in any case (run.json says whether it converged).
//  - After relaxation the platens are brought back to touch the granule's lowest and highest
//    surfaces (the liquid draws it in a little), and that gap is h_0 = D, the initial height, used
//    for the strain, for sigma_zz = 4F / (pi D^2) and for the sphere of radius D/2 - d_max in
//    which the packing fraction is measured on every row (granule_height, granule.hpp).
//  - A debonding distance is a fraction of the configured particles.d_max.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/liquid/liquid.hpp"
#include "agglo/setup/config.hpp"
#include "agglo/setup/run_summary.hpp"

namespace agglo {

struct SeriesRow {
  std::uint64_t step = 0;
  double time = 0;                    // since loading began (s)
  double strain = 0;                  // -ln(h / h_0)
  double gap = 0;                     // platen gap h (m)
  double force_top = 0;               // compressive load on the top platen (N)
  double force_bottom = 0;            // ... on the bottom platen (N)
  double stress_wall = 0;             // 4 F_top / (pi D^2) (Pa)
  double stress_internal = 0;         // Love-Weber sigma_zz over pi D^2 h / 4 (Pa)
  double stress_internal_sphere = 0;  // ... over pi D^3 / 6 (Pa)
  double stress_ratio = 0;            // stress_wall / sigma_c (measure.mean_radius's)
  double stress_ratio_number = 0;     // ... over gamma_s / number-mean radius
  double stress_ratio_volume = 0;     // ... over gamma_s / volume-mean radius
  double wet_coordination = 0;
  double contact_coordination = 0;
  std::uint64_t bonds = 0, bonds_formed = 0, bonds_broken = 0;
  double kinetic_energy = 0;    // (J)
  double liquid_total = 0;      // sum of bonds and films (m^3)
  double liquid_audit = 0;      // its relative error
  double packing_fraction = 0;  // inside the sphere of radius D/2 - d_max (docs/model.md)
  double wet_coordination_without_rattlers = 0;  // over particles with >= 2 bonds
  // The granule's contact with the top platen: the particles that touch it, the radius a of the
  // disc they cover (sqrt(2 <rho^2>) about their centroid, rho in the platen's plane: a full
  // disc's <rho^2> is a^2 / 2), and the load over that disc, F_top / (pi a^2) (Pa; 0 while fewer
  // than two particles touch). As a flattened granule spreads, 4 F / (pi D^2) can rise while this
  // does not.
  std::uint64_t platen_contacts = 0;
  double platen_contact_radius = 0;  // (m)
  double stress_platen_contact = 0;  // (Pa)
};

// Column names of series.csv, in order, and one row as CSV text.
std::string series_header();
std::string series_line(const SeriesRow& row);

class CompressionTest {
 public:
  enum class Phase : std::uint8_t { relax = 0, load = 1, done = 2 };

  // Places the platens, checks the time step (InputError if unstable), activates the liquid.
  CompressionTest(const Config& config, ParticleStore granule);

  // Runs at most `steps` steps; returns early (false) when loading begins, so observers see its
  // first state; true once done.
  bool advance(std::uint64_t steps);

  Phase phase() const { return phase_; }
  const Simulation& simulation() const { return *sim_; }
  const std::vector<SeriesRow>& series() const { return series_; }
  SeriesRow measure() const;
  double strain() const;
  double platen_gap() const;
  // Steps the loading phase takes in all.
  std::uint64_t loading_steps() const { return loading_steps_; }
  std::uint64_t loading_steps_done() const;

  double sigma_c() const { return sigma_c_; }
  double diameter() const { return diameter_; }
  double platen_speed() const { return platen_speed_; }
  double inertial_number() const { return inertial_number_; }
  double liquid_volume() const { return liquid_volume_; }
  double mean_radius() const { return mean_radius_; }
  bool relaxed() const { return relaxed_; }
  const StabilityLimits& stability() const { return limits_; }

  // Wall-clock seconds spent on this run, over all its invocations (kept in the checkpoint).
  void add_wall_seconds(double seconds) { wall_seconds_ += seconds; }
  double wall_seconds() const { return wall_seconds_; }
  const Config& config() const { return config_; }

  // What run.json records about the protocol, and the summary (summary.json, docs/apps.md "The
  // experiment, step by step").
  nlohmann::json protocol_json() const;
  RunSummary summary() const;

  // Checkpoint payload: the configuration, the simulation and the protocol's own state (phase,
  // h_0, the series so far). `origin` names the payload's file in errors.
  std::string save() const;
  static std::unique_ptr<CompressionTest> load(const std::string& payload,
                                               const std::string& origin);

 private:
  CompressionTest() = default;
  void start_loading();
  void record_row();
  void derive(const Config& config);
  // How much liquid and how it sat at activation (run.json and summary.json,
  // docs/model.md#how-much-liquid).
  nlohmann::json liquid_json() const;

  Config config_;
  std::unique_ptr<Simulation> sim_;
  StabilityLimits limits_;
  Phase phase_ = Phase::relax;
  bool relaxed_ = false;
  std::size_t top_ = 1, bottom_ = 0;  // wall indices
  double h0_ = 0, diameter_ = 0, mean_radius_ = 0, sigma_c_ = 0;
  double platen_speed_ = 0, inertial_number_ = 0, liquid_volume_ = 0;
  double relax_energy_ = 0;  // kinetic energy per particle that counts as at rest (J)
  std::uint64_t relax_steps_max_ = 0, load_start_step_ = 0, loading_steps_ = 0;
  double start_phi_ = 0, start_phi_outer_ = 0, start_wet_z_ = 0, start_contact_z_ = 0;
  double wall_seconds_ = 0;
  // sigma_c under both means (sigma_c_ is measure.mean_radius's); the number one sets the speed.
  double volume_mean_radius_ = 0, sigma_c_number_ = 0, sigma_c_volume_ = 0;
  double liquid_volume_ratio_ = 0, activation_rupture_distance_ = 0;
  double start_wet_z_without_rattlers_ = 0;
  std::uint64_t activation_bonds_ = 0;
  PendularCheck pendular_;
  std::vector<SeriesRow> series_;
};

}  // namespace agglo
