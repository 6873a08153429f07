#pragma once
// The paper's trends (docs/reproduction.md), each turned into an explicit test on the study's
// numbers. The criteria are ours (the paper states the trends in words); they are written out in
// report.md beside each verdict, and every threshold is a named constant in trends.cpp.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tables.hpp"

namespace agglo::study {

struct Trend {
  enum class Verdict { holds, fails, unchecked };
  std::string id;         // "peak", "friction", ...
  std::string claim;      // the paper's sentence
  std::string criterion;  // how it is decided here
  Verdict verdict = Verdict::unchecked;
  std::vector<std::string> numbers;  // the numbers that decide it, one line each
  nlohmann::json data;               // the same, for study.json
};

// The summary fields a trend reads: which sigma_p/sigma_c (the configured mean's, or a named
// one) and which Z (all bonds, or without the particles with fewer than two).
struct TrendFields {
  const char* stress_ratio = "peak_stress_ratio";
  const char* wet_coordination = "wet_coordination";
};

// Every trend of the paper under the configured conventions (peak_stress_ratio, Z of all bonds).
std::vector<Trend> check_trends(const Grid& grid, const std::vector<GridPoint>& points,
                                const std::vector<RunRecord>& runs);

// The trends that the conventions can turn (the size-ratio ones and Rumpf's) under `fields`.
std::vector<Trend> check_convention_trends(const Grid& grid, const std::vector<GridPoint>& points,
                                           const TrendFields& fields);
// The four combinations: number and volume mean radius x Z of all bonds and without rattlers.
std::vector<TrendFields> convention_fields();

// One run passes the "peak" trend's test: a peak found, a smooth decline after it.
bool well_defined_peak(const RunRecord& run);

std::string to_string(Trend::Verdict verdict);  // "holds", "does not hold", "not checked"
nlohmann::json to_json(const std::vector<Trend>& trends);

}  // namespace agglo::study
