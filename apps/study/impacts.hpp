#pragma once
// The results of a study of impacts (study.impact_velocity, study.impact_angle;
// docs/studies.md#impact-studies): study.csv (every run: its point, then every field of its
// impact/summary.json, as for compressions), study.json (per size ratio, friction, angle and
// velocity the mean, sample standard deviation and count over the granules of kImpactAggregated;
// per size ratio, friction and angle the velocity of half damage), impact_regime.png with its
// data (impact_regime.dat) and gnuplot script, and report.md.
#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agglo/setup/config.hpp"
#include "grid.hpp"
#include "report.hpp"
#include "tables.hpp"

namespace agglo::study {

// The summary fields aggregated per point of an impact grid (docs/model.md#impact-test).
inline constexpr std::array<const char*, 8> kImpactAggregated = {
    "damage_ratio",  "largest_fragment_mass_fraction",
    "capture_ratio", "restitution",
    "expansion_max", "fragments",
    "fines",         "energy_balance_error"};

struct ImpactPoint {
  double size_ratio = 0, friction = 0, angle = 0, velocity = 0;
  int runs = 0;                       // finished runs (granules) it holds
  std::map<std::string, Stat> stats;  // by summary field, every name of kImpactAggregated
  const Stat& at(const std::string& field) const { return stats.at(field); }
};

// Per (size ratio, friction, angle, velocity), in that order of nesting, velocities ascending; a
// point with no finished run has count 0.
std::vector<ImpactPoint> aggregate_impacts(const Grid& grid, const std::vector<RunRecord>& runs);

// The velocity at which the damage ratio reaches `level`: between the first two consecutive
// velocities (ascending) whose damage brackets it, interpolated linearly in log(velocity). Unset
// when none do; `note` then says why (reached already at the smallest velocity, never reached,
// fewer than two velocities with a value).
struct HalfDamage {
  std::optional<double> velocity;
  std::string note;
};
HalfDamage damage_velocity(const std::vector<double>& velocities, const std::vector<double>& damage,
                           double level = 0.5);

// Writes study.csv, study.json, impact_regime.{dat,gp,png} and report.md into `out`; returns why
// the picture is missing ("" if drawn or turned off with gnuplot = "none").
struct ImpactResults {
  std::string figure_problem;
  bool drawn = false;
};
ImpactResults write_impact_results(const std::filesystem::path& out, const Config& config,
                                   const Grid& grid, const std::vector<RunRecord>& runs,
                                   const std::vector<FailedPoint>& failed,
                                   const std::string& gnuplot);

}  // namespace agglo::study
