#include "tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "agglo/base/errors.hpp"
#include "agglo/base/version.hpp"

namespace agglo::study {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream s(line);
  for (std::string cell; std::getline(s, cell, ',');)
    cells.push_back(cell);
  return cells;
}

// The two columns the study plots, by name (series.csv names its columns: docs/apps.md, "The
// experiment, step by step").
void read_series(const fs::path& path, RunRecord& run) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return;
  const std::vector<std::string> names = split(line);
  std::size_t strain = names.size(), ratio = names.size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "strain") strain = i;
    if (names[i] == "stress_ratio") ratio = i;
  }
  if (strain == names.size() || ratio == names.size()) return;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    if (cells.size() != names.size()) continue;  // a torn last line
    run.strain.push_back(std::strtod(cells[strain].c_str(), nullptr));
    run.stress_ratio.push_back(std::strtod(cells[ratio].c_str(), nullptr));
  }
}

std::string csv_cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_unsigned()) return fmt::format("{}", v.get<std::uint64_t>());
  if (v.is_number_integer()) return fmt::format("{}", v.get<std::int64_t>());
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  std::string text = v.is_string() ? v.get<std::string>() : v.dump();
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

nlohmann::json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

RunRecord read_run(const fs::path& runs_dir, const Point& point) {
  RunRecord run;
  run.point = &point;
  const fs::path summary = runs_dir / point.name / point.summary_file();
  std::ifstream in(summary);
  std::ostringstream text;
  text << in.rdbuf();
  run.summary = nlohmann::json::parse(text.str(), nullptr, false);
  if (!in || !run.summary.is_object())
    throw RunError(fmt::format("{}: not a summary (a JSON object)", summary.string()));
  // An impact's summary has no peak and it writes no stress-strain series.
  if (!point.impact) {
    run.typed = RunSummary::from_json(run.summary);
    read_series(runs_dir / point.name / "compress/series.csv", run);
  }
  std::ifstream granule(runs_dir / point.name / "granule/granule.json");
  if (granule) {
    std::ostringstream g;
    g << granule.rdbuf();
    run.granule = nlohmann::json::parse(g.str(), nullptr, false);
    if (!run.granule.is_object()) run.granule = nullptr;
  }
  return run;
}

Stat statistics(const std::vector<double>& values) {
  Stat s;
  double sum = 0;
  for (const double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++s.count;
    }
  if (s.count == 0) return {NAN, NAN, 0};
  s.mean = sum / s.count;
  double squares = 0;
  for (const double v : values)
    if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
  s.std = s.count > 1 ? std::sqrt(squares / (s.count - 1)) : 0.0;
  return s;
}

std::vector<GridPoint> aggregate(const Grid& grid, const std::vector<RunRecord>& runs) {
  std::vector<GridPoint> points;
  for (std::size_t a = 0; a < grid.size_ratios.size(); ++a)
    for (std::size_t m = 0; m < grid.frictions.size(); ++m) {
      GridPoint g;
      g.size_index = a;
      g.friction_index = m;
      g.size_ratio = grid.size_ratios[a];
      g.friction = grid.frictions[m];
      std::map<std::string, std::vector<double>> values;
      for (const RunRecord& r : runs) {
        if (r.point->size_index != a || r.point->friction_index != m) continue;
        ++g.runs;
        g.peaks_found += r.typed.peak_found;
        for (const char* field : kAggregated) {
          const auto v = r.summary.find(field);
          values[field].push_back(v != r.summary.end() && v->is_number() ? v->get<double>() : NAN);
        }
      }
      for (const char* field : kAggregated)
        g.stats[field] = statistics(values[field]);
      points.push_back(std::move(g));
    }
  return points;
}

std::string study_csv(const std::vector<RunRecord>& runs) {
  std::vector<std::string> fields, granule_fields;
  // Every summary field (a nested one as its JSON text); of granule.json the numbers and flags
  // only (its texts are a path, a version and the whole configuration).
  const auto add = [](std::vector<std::string>& list, const nlohmann::json& object,
                      bool numbers_only) {
    if (!object.is_object()) return;
    for (const auto& item : object.items())
      if ((!numbers_only || item.value().is_number() || item.value().is_boolean()) &&
          std::find(list.begin(), list.end(), item.key()) == list.end())
        list.push_back(item.key());
  };
  for (const RunRecord& r : runs)
    add(fields, r.summary, false);
  for (const RunRecord& r : runs)
    add(granule_fields, r.granule, true);
  const bool liquids = std::any_of(runs.begin(), runs.end(),
                                   [](const RunRecord& r) { return !r.point->liquid.empty(); });
  std::string out = liquids ? "run,size_ratio,sample,liquid,friction,seed"
                            : "run,size_ratio,sample,friction,seed";
  for (const std::string& f : fields) {
    out += ',';
    out += f;
  }
  for (const std::string& f : granule_fields) {
    out += ",granule_";
    out += f;
  }
  out += '\n';
  const auto cell = [&out](const nlohmann::json& object, const std::string& field) {
    out += ',';
    if (!object.is_object()) return;
    if (const auto v = object.find(field); v != object.end()) out += csv_cell(*v);
  };
  for (const RunRecord& r : runs) {
    const Point& p = *r.point;
    if (liquids)
      out += fmt::format("{},{},{},{},{},{}", p.name, p.size_ratio, p.sample, p.liquid, p.friction,
                         p.seed);
    else
      out += fmt::format("{},{},{},{},{}", p.name, p.size_ratio, p.sample, p.friction, p.seed);
    for (const std::string& f : fields)
      cell(r.summary, f);
    for (const std::string& f : granule_fields)
      cell(r.granule, f);
    out += '\n';
  }
  return out;
}

nlohmann::json study_json(const Grid& grid, const std::vector<GridPoint>& points,
                          const std::vector<std::string>& failed, const nlohmann::json& trends) {
  nlohmann::json list = nlohmann::json::array();
  for (const GridPoint& g : points) {
    nlohmann::json j = {{"size_ratio", g.size_ratio},
                        {"friction", g.friction},
                        {"runs", g.runs},
                        {"peaks_found", g.peaks_found}};
    for (const char* field : kAggregated) {
      const Stat& s = g.at(field);
      j[field] = {
          {"mean", number_or_null(s.mean)}, {"std", number_or_null(s.std)}, {"count", s.count}};
    }
    list.push_back(std::move(j));
  }
  return {{"app", "agglo-study"},
          {"version", std::string(agglo::version())},
          {"commit", std::string(agglo::commit())},
          {"grid",
           {{"size_ratio", grid.size_ratios},
            {"friction", grid.frictions},
            {"samples", grid.samples},
            {"points", grid.points.size()}}},
          {"statistics",
           "mean, sample standard deviation (n - 1; 0 for one sample) and count over the "
           "finished samples of each (size_ratio, friction)"},
          {"points", std::move(list)},
          {"failed", failed},
          {"trends", trends}};
}

}  // namespace agglo::study
