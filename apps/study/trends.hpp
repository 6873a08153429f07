#pragma once
// The paper's trends (SPEC §5), each turned into an explicit test on the study's numbers. The
// criteria are ours (the paper states the trends in words); they are written out in report.md
// beside each verdict, and every threshold is a named constant in trends.cpp.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tables.hpp"

namespace agglo::study {

struct Trend {
  enum class Verdict { holds, fails, unchecked };
  std::string id;         // "peak", "friction", ...
  std::string claim;      // SPEC §5's sentence
  std::string criterion;  // how it is decided here
  Verdict verdict = Verdict::unchecked;
  std::vector<std::string> numbers;  // the numbers that decide it, one line each
  nlohmann::json data;               // the same, for study.json
};

std::vector<Trend> check_trends(const Grid& grid, const std::vector<GridPoint>& points,
                                const std::vector<RunRecord>& runs);

std::string to_string(Trend::Verdict verdict);  // "holds", "does not hold", "not checked"
nlohmann::json to_json(const std::vector<Trend>& trends);

}  // namespace agglo::study
