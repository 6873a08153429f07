#pragma once
// The study's tables: every finished run's summary.json, one row each (study.csv), and per grid
// point (size ratio, friction) the mean, sample standard deviation and count over samples of the
// measures the paper plots (study.json).
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agglo/setup/run_summary.hpp"
#include "grid.hpp"

namespace agglo::study {

// One finished run: its point and what its last stage's folder holds (compress/, or impact/ for
// an impact).
struct RunRecord {
  const Point* point = nullptr;
  nlohmann::json summary;  // its summary.json, every field (study.csv's columns)
  RunSummary typed;        // a compression's, read by RunSummary::from_json(); empty for an impact
  nlohmann::json granule;  // granule/granule.json (what agglo-extract reports), null if absent
  // A compression's, from compress/series.csv (empty if it is missing or for an impact): strain
  // and stress_wall / sigma_c.
  std::vector<double> strain, stress_ratio;
};

// Reads DIR/runs/<point>/<Point::summary_file()> (and a compression's compress/series.csv);
// throws RunError naming the file if summary.json is not a JSON object.
RunRecord read_run(const std::filesystem::path& runs_dir, const Point& point);

// Mean, sample standard deviation (n - 1 in the denominator; 0 for a single value) and count of
// the finite values; mean and std are NaN when there are none. Summed in the order given, so the
// result does not depend on anything but the values.
struct Stat {
  double mean = 0, std = 0;
  int count = 0;
};
Stat statistics(const std::vector<double>& values);

// The summary fields aggregated per grid point: the study's four (sigma_p/sigma_c, eps_p, Phi, Z;
// docs/model.md#studies) first, then two that the report uses (the peak in Pa, for the wording of
// the paper's findings in docs/reproduction.md, and the contact coordination), then the same under
// both mean radii and Z without rattlers (the conventions of docs/model.md#measures), and how much
// liquid the granule held (docs/model.md#how-much-liquid).
inline constexpr std::array<const char*, 12> kAggregated = {
    "peak_stress_ratio",
    "peak_strain",
    "packing_fraction",
    "wet_coordination",
    "peak_stress",
    "contact_coordination",
    "peak_stress_ratio_number",
    "peak_stress_ratio_volume",
    "wet_coordination_without_rattlers",
    "liquid_volume_ratio",
    "liquid_rupture_distance_over_d_max",
    "liquid_pendular_fraction_at_activation"};

struct GridPoint {
  std::size_t size_index = 0, friction_index = 0;
  double size_ratio = 0, friction = 0;
  int runs = 0;                       // finished runs (samples) it holds
  int peaks_found = 0;                // of which summary.json says peak_found
  std::map<std::string, Stat> stats;  // by summary field, every name of kAggregated
  const Stat& at(const std::string& field) const { return stats.at(field); }
};

// Per (size ratio, friction) in grid order; a grid point with no finished run has count 0.
std::vector<GridPoint> aggregate(const Grid& grid, const std::vector<RunRecord>& runs);

// study.csv: columns run, size_ratio, sample, (liquid, when the study sweeps amounts,) friction,
// seed, then every field found in the
// summaries (in the order of the first summary, fields only later ones hold appended), then the
// numbers and flags of granule.json as granule_<field>; numbers in the shortest text that reads
// back to the same double.
std::string study_csv(const std::vector<RunRecord>& runs);

// study.json: the grid, the aggregates per grid point, the points that failed and the trends.
nlohmann::json study_json(const Grid& grid, const std::vector<GridPoint>& points,
                          const std::vector<std::string>& failed, const nlohmann::json& trends);

// A double as JSON: null when not finite (JSON has no NaN).
nlohmann::json number_or_null(double value);

}  // namespace agglo::study
