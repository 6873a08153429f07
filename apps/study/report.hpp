#pragma once
// DIR/report.md: what was run, the table of grid points, the pictures and the paper's trends
// (docs/reproduction.md) with their criteria and the numbers that decide them. A pure function of
// the runs' results (no clock, no host names), so rerunning a finished study writes the same
// report.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "figures.hpp"
#include "trends.hpp"

namespace agglo::study {

struct FailedPoint {
  std::string name;                             // "sr2/s0/mu0.40"
  std::string message;                          // why
  std::optional<int> exit_code = std::nullopt;  // of its agglo-run, if it ran and ended
};

// study.json's "failures": one object a failed point (run, exit_code or null, message).
nlohmann::json failures_json(const std::vector<FailedPoint>& failed);

struct ReportInput {
  const Config* config = nullptr;
  const Grid* grid = nullptr;
  const std::vector<GridPoint>* points = nullptr;
  const std::vector<RunRecord>* runs = nullptr;
  const std::vector<FailedPoint>* failed = nullptr;
  const std::vector<Trend>* trends = nullptr;
  const FigureResult* figures = nullptr;
};

std::string report_markdown(const ReportInput& in);

// A study that sweeps liquid amounts (study.liquid): each amount's grid and aggregates.
struct LiquidStudy {
  std::string label;  // its folder, "dd0.1"
  std::string item;   // as study.liquid lists it, "debonding_distance=0.1"
  Grid grid;          // liquid_subgrid
  std::vector<GridPoint> points;
};

// The top report of such a study: the amounts side by side, and every trend that a convention
// can turn under every amount and convention (each amount's own report is in its folder).
std::string liquid_report_markdown(const Config& config, const Grid& grid,
                                   const std::vector<LiquidStudy>& studies,
                                   const std::vector<FailedPoint>& failed);

}  // namespace agglo::study
