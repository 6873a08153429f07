#pragma once
// A convergence study (study.variants): every variant compresses the granules of the base
// condition (the configuration itself), so the paired change of sigma_p/sigma_c on one granule is
// the setting's alone. DIR/report.md sets each variant beside its base, per size ratio and
// friction, and says whether sigma_p stays within the base's sample scatter; one figure per
// setting that varies alone (DIR/convergence_<key>.png, with its .dat and .gp).
//
// Decided: a variant keeps sigma_p when the mean over samples of its paired relative change
// (variant / base - 1 on the same granule) is no larger than the base's relative sample standard
// deviation (sd / mean of sigma_p/sigma_c over its samples); with fewer than two samples the
// scatter is unknown and the verdict is "not checked".
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "report.hpp"
#include "tables.hpp"

namespace agglo::study {

// One (liquid amount, variant) of the study, its runs and aggregates.
struct ConditionStudy {
  std::string label;    // its folder, "base", "dd0.1/spring_safety0.05"
  std::string liquid;   // the study.liquid item, "" when none is swept
  std::string variant;  // the study.variants item, "" for the base
  Config config;        // condition_config
  Grid grid;            // condition_subgrid
  std::vector<GridPoint> points;
  std::vector<RunRecord> runs;
};

// The paired comparison of one variant with its base at one (size ratio, friction).
struct VariantChange {
  Stat base, variant;         // sigma_p/sigma_c over samples
  Stat change;                // variant / base - 1 over the samples both have
  double base_scatter = NAN;  // base.std / base.mean
  enum class Verdict { within, beyond, unchecked } verdict = Verdict::unchecked;
};

VariantChange compare_to_base(const ConditionStudy& base, const ConditionStudy& variant,
                              std::size_t size_index, std::size_t friction_index,
                              const char* field = "peak_stress_ratio");

struct ConvergenceResult {
  nlohmann::json json;  // for study.json
  std::string figure_problem;
  bool drawn_any = false;
};

// Writes DIR/report.md and the figures; `conditions` in grid order (Grid::conditions).
ConvergenceResult write_convergence(const std::filesystem::path& out, const Config& config,
                                    const Grid& grid, const std::vector<ConditionStudy>& conditions,
                                    const std::vector<FailedPoint>& failed,
                                    const std::string& gnuplot);

}  // namespace agglo::study
