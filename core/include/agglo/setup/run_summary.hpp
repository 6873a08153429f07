#pragma once
// What agglo-compress reports of one test (summary.json, docs/apps.md "The experiment, step by
// step"), as one type: the writer (CompressionTest::summary()) fills it, the readers
// (agglo-compress's picture, agglo-run's outcome, agglo-study's runner, tables and trends) read it
// through from_json(), so every field a program relies on has one name and one type, written here
// once (kNumbers, kCounts).
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

namespace agglo {

struct RunSummary {
  static constexpr double kMissing = NAN;

  bool peak_found = false;
  double peak_stress = kMissing;        // (Pa)
  double peak_stress_ratio = kMissing;  // sigma_p / sigma_c, sigma_c of measure.mean_radius
  double peak_stress_ratio_number = kMissing, peak_stress_ratio_volume = kMissing;
  double peak_strain = kMissing;
  double sigma_c = kMissing, sigma_c_number = kMissing, sigma_c_volume = kMissing;  // (Pa)
  std::string mean_radius_convention;
  double packing_fraction = kMissing, packing_fraction_outer = kMissing;
  double wet_coordination = kMissing, wet_coordination_without_rattlers = kMissing;
  double contact_coordination = kMissing;
  double diameter = kMissing, mean_radius = kMissing, volume_mean_radius = kMissing;  // (m)
  double liquid_volume = kMissing;                                                    // (m^3)
  double liquid_audit_max_rel_error = kMissing;
  double inertial_number = kMissing, platen_speed = kMissing, dt = kMissing;
  double wall_seconds = kMissing, particle_steps_per_second = kMissing;
  std::uint64_t particles = 0, steps = 0, lost_bonds = 0;
  int threads = 0;  // set by agglo-compress; 0: not recorded
  // The liquid record at activation (CompressionTest::liquid_json()), written flat as
  // liquid_<name> fields: study.csv takes one column a field.
  nlohmann::json liquid = nlohmann::json::object();

  // The fields of each kind by name, in summary.json's names.
  static constexpr std::array<std::pair<const char*, double RunSummary::*>, 23> kNumbers = {{
      {"peak_stress", &RunSummary::peak_stress},
      {"peak_stress_ratio", &RunSummary::peak_stress_ratio},
      {"peak_stress_ratio_number", &RunSummary::peak_stress_ratio_number},
      {"peak_stress_ratio_volume", &RunSummary::peak_stress_ratio_volume},
      {"peak_strain", &RunSummary::peak_strain},
      {"sigma_c", &RunSummary::sigma_c},
      {"sigma_c_number", &RunSummary::sigma_c_number},
      {"sigma_c_volume", &RunSummary::sigma_c_volume},
      {"packing_fraction", &RunSummary::packing_fraction},
      {"packing_fraction_outer", &RunSummary::packing_fraction_outer},
      {"wet_coordination", &RunSummary::wet_coordination},
      {"wet_coordination_without_rattlers", &RunSummary::wet_coordination_without_rattlers},
      {"contact_coordination", &RunSummary::contact_coordination},
      {"diameter", &RunSummary::diameter},
      {"mean_radius", &RunSummary::mean_radius},
      {"volume_mean_radius", &RunSummary::volume_mean_radius},
      {"liquid_volume", &RunSummary::liquid_volume},
      {"liquid_audit_max_rel_error", &RunSummary::liquid_audit_max_rel_error},
      {"inertial_number", &RunSummary::inertial_number},
      {"platen_speed", &RunSummary::platen_speed},
      {"dt", &RunSummary::dt},
      {"wall_seconds", &RunSummary::wall_seconds},
      {"particle_steps_per_second", &RunSummary::particle_steps_per_second},
  }};
  static constexpr std::array<std::pair<const char*, std::uint64_t RunSummary::*>, 3> kCounts = {{
      {"particles", &RunSummary::particles},
      {"steps", &RunSummary::steps},
      {"lost_bonds", &RunSummary::lost_bonds},
  }};

  nlohmann::json to_json() const;
  // Lenient, as a study's report must be over damaged or older files: a field missing or of
  // another type reads as its default (NaN, false, 0, empty); fields it does not know are kept
  // in `liquid` when named liquid_<name>, and otherwise left.
  static RunSummary from_json(const nlohmann::json& j);
};

}  // namespace agglo
