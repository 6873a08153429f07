// agglo-study as a user runs it. A tiny real study end to end (every run folder, one packing per
// size ratio shared by the frictions, the tables against the summaries, the figures, the report;
// SIGTERM then a resume; a rerun that skips everything to the same bits; one deleted summary
// rerun alone; one damaged granule reported as a failed point while the others stand). The
// aggregation and the trend verdicts on synthetic summaries against values worked out by hand.
// Bad grids refused before anything runs; a missing gnuplot reported with tables still written.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app_runner.hpp"
#include "files.hpp"
#include "tiny_study.hpp"

namespace agglo {
namespace {

using test::read_all;
using test::write_all;

namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& path) {
  return json::parse(read_all(path));
}

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, sep))
    cells.push_back(cell);
  if (!line.empty() && line.back() == sep) cells.push_back("");
  return cells;
}

// study.csv as rows of name -> text.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};
Csv read_csv(const fs::path& path) {
  Csv csv;
  std::istringstream in(read_all(path));
  std::string line;
  std::getline(in, line);
  csv.header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    EXPECT_EQ(cells.size(), csv.header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size() && i < csv.header.size(); ++i)
      row[csv.header[i]] = cells[i];
    csv.rows.push_back(row);
  }
  return csv;
}

bool has_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

bool is_png(const fs::path& path) {
  return read_all(path).rfind("\x89PNG\r\n\x1a\n", 0) == 0;
}

std::string folder(const std::string& name) {
  return ::testing::TempDir() + "agglo_study/" + name;
}

// Mean and sample standard deviation worked out the long way, for the comparisons below.
std::pair<double, double> mean_std(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v)
    sum += x;
  const double mean = sum / static_cast<double>(v.size());
  double sq = 0;
  for (double x : v)
    sq += (x - mean) * (x - mean);
  return {mean, v.size() > 1 ? std::sqrt(sq / static_cast<double>(v.size() - 1)) : 0.0};
}

const json* grid_point(const json& study, double size_ratio, double friction) {
  for (const json& p : study["points"])
    if (p["size_ratio"] == size_ratio && p["friction"] == friction) return &p;
  return nullptr;
}

std::string verdict(const json& study, const std::string& id) {
  for (const json& t : study["trends"])
    if (t["id"] == id) return t["verdict"];
  return "(missing)";
}

// ---------------------------------------------------------------------------------------------
// A real tiny study: 2 size ratios x 2 frictions x 1 sample, ~150-particle granules, a short
// strain at a large inertial number.

const char* const kTiny = test::kTinyStudy;

const char* kTinyRuns[] = {"sr1/s0/mu0.00", "sr1/s0/mu0.60", "sr2/s0/mu0.00", "sr2/s0/mu0.60"};

std::string tiny_args(const std::string& dir) {
  return "--config " + std::string(AGGLO_SOURCE_DIR) + "/data/presets/quick.toml --config " + dir +
         "/tiny.toml --out " + dir + "/study";
}

std::map<std::string, fs::file_time_type> summary_times(const fs::path& runs) {
  std::map<std::string, fs::file_time_type> t;
  for (const char* name : kTinyRuns)
    if (fs::exists(runs / name / "compress/summary.json"))
      t[name] = fs::last_write_time(runs / name / "compress/summary.json");
  return t;
}

// Starts agglo-study in the background and sends it SIGTERM once a compression is loading.
int interrupt_study(const std::string& args) {
  const std::string command =
      "exec " + std::string(AGGLO_APP_DIR) + "/agglo-study " + args + " --quiet >/dev/null 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
    ::_exit(127);
  }
  const std::string out = split(args, ' ').back();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  int status = 0;
  for (;;) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return -1;  // ended before the signal
    bool loading = false;
    for (const char* name : kTinyRuns)
      loading = loading || fs::exists(fs::path(out) / "runs" / name / "compress/series.csv");
    if (loading || std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGTERM);
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(StudyApp, TinyStudyEndToEnd) {
  const std::string dir = folder("tiny");
  fs::remove_all(dir);
  write_all(dir + "/tiny.toml", kTiny);
  const fs::path out = dir + "/study", runs = out / "runs";
  const bool gnuplot = has_gnuplot();
  const int ok = gnuplot ? 0 : 1;  // documented: no gnuplot, no pictures, exit 1
  if (!gnuplot) std::printf("gnuplot is not on PATH: the figure checks are skipped\n");

  // SIGTERM while a point is compressing: forwarded, exit 143, the running points checkpoint.
  EXPECT_EQ(interrupt_study(tiny_args(dir)), 143);
  EXPECT_FALSE(fs::exists(out / "study.csv"));

  // Run to the end: resumes what was interrupted.
  const test::AppResult first = test::run_app("study", tiny_args(dir));
  ASSERT_EQ(first.exit_code, ok) << first.output;
  EXPECT_NE(first.output.find("4/4 points done"), std::string::npos) << first.output;

  // Every run folder holds a finished compression; one packing per size ratio, shared.
  for (const char* name : kTinyRuns) {
    EXPECT_TRUE(fs::exists(runs / name / "compress/summary.json")) << name;
    EXPECT_TRUE(fs::exists(runs / name / "study_point.toml")) << name;
  }
  for (const char* sr : {"sr1", "sr2"}) {
    const fs::path lead = runs / sr / "s0/mu0.00", other = runs / sr / "s0/mu0.60";
    EXPECT_EQ(read_all(lead / "pack/packing.xyzr"), read_all(other / "pack/packing.xyzr")) << sr;
    EXPECT_EQ(read_all(lead / "granule/granule.xyzr"), read_all(other / "granule/granule.xyzr"));
    EXPECT_NE(read_all(other / "agglo-run.log").find("reusing the packing"), std::string::npos)
        << read_all(other / "agglo-run.log");
  }
  EXPECT_NE(read_all(runs / "sr1/s0/mu0.00/pack/packing.xyzr"),
            read_all(runs / "sr2/s0/mu0.00/pack/packing.xyzr"));

  // study.csv: one row per run, every parameter, every summary field with its exact value.
  const Csv csv = read_csv(out / "study.csv");
  ASSERT_EQ(csv.rows.size(), 4u);
  for (const char* col :
       {"run", "size_ratio", "sample", "friction", "seed", "granule_packing_fraction"})
    EXPECT_NE(std::find(csv.header.begin(), csv.header.end(), col), csv.header.end()) << col;
  for (const auto& row : csv.rows) {
    const json summary = read_json(runs / row.at("run") / "compress/summary.json");
    for (const auto& [key, value] : summary.items()) {
      ASSERT_TRUE(row.count(key)) << "study.csv lacks " << key;
      if (value.is_number_float()) {
        EXPECT_EQ(std::strtod(row.at(key).c_str(), nullptr), value.get<double>()) << key;
      } else if (value.is_boolean()) {
        EXPECT_EQ(row.at(key), value.get<bool>() ? "true" : "false") << key;
      } else if (value.is_number()) {
        EXPECT_EQ(row.at(key), value.dump()) << key;
      }
    }
    const std::string point = read_all(runs / row.at("run") / "study_point.toml");
    EXPECT_NE(point.find("seed = " + row.at("seed")), std::string::npos) << point;
  }
  EXPECT_EQ(csv.rows[0].at("seed"), csv.rows[1].at("seed"));  // one packing per group
  EXPECT_NE(csv.rows[0].at("seed"), csv.rows[2].at("seed"));

  // study.json: the aggregates recomputed from the rows.
  const json study = read_json(out / "study.json");
  ASSERT_EQ(study["points"].size(), 4u);
  for (const auto& row : csv.rows) {
    const json* p =
        grid_point(study, std::stod(row.at("size_ratio")), std::stod(row.at("friction")));
    ASSERT_NE(p, nullptr) << row.at("run");
    for (const char* field :
         {"peak_stress_ratio", "peak_strain", "packing_fraction", "wet_coordination"}) {
      EXPECT_EQ((*p)[field]["count"], 1) << field;
      EXPECT_EQ((*p)[field]["mean"].get<double>(), std::strtod(row.at(field).c_str(), nullptr));
      EXPECT_EQ((*p)[field]["std"].get<double>(), 0.0) << field;
    }
  }

  // Figures, with their data and scripts beside them.
  for (const char* fig : {"fig3_stress_strain", "fig4_peak_vs_friction", "fig5_size_ratio"}) {
    EXPECT_TRUE(fs::exists(out / (std::string(fig) + ".dat"))) << fig;
    EXPECT_TRUE(fs::exists(out / (std::string(fig) + ".gp"))) << fig;
    if (gnuplot) {
      EXPECT_TRUE(is_png(out / (std::string(fig) + ".png"))) << fig;
    }
  }

  // The report names every trend with a verdict.
  const std::string report = read_all(out / "report.md");
  ASSERT_EQ(study["trends"].size(), 6u);
  for (const json& t : study["trends"]) {
    const std::string id = t["id"], claim = t["claim"], said = t["verdict"];
    EXPECT_NE(report.find(fmt::format("{} — {}", claim, said)), std::string::npos) << id;
    EXPECT_NE(report.find(fmt::format("(`{}`)", id)), std::string::npos) << id;
  }
  EXPECT_NE(report.find("| size ratio | μ |"), std::string::npos);
  if (gnuplot) {
    EXPECT_NE(report.find("![Fig. 4"), std::string::npos);
  }

  // A rerun skips every point and writes the same bits.
  const std::string csv_text = read_all(out / "study.csv"),
                    json_text = read_all(out / "study.json");
  const auto times = summary_times(runs);
  const test::AppResult again = test::run_app("study", tiny_args(dir));
  EXPECT_EQ(again.exit_code, ok) << again.output;
  EXPECT_NE(again.output.find("(4 already finished)"), std::string::npos) << again.output;
  EXPECT_EQ(read_all(out / "study.csv"), csv_text);
  EXPECT_EQ(read_all(out / "study.json"), json_text);
  EXPECT_EQ(summary_times(runs), times);

  // The records of scripts/study-records, copied elsewhere as a repository holds them: they
  // rebuild the same study.csv with --report-only, and a study run into them skips every point.
  {
    const std::string records = dir + "/records";
    fs::remove_all(records);
    const std::string copy = "bash " + std::string(AGGLO_SOURCE_DIR) + "/scripts/study-records " +
                             out.string() + " " + records + " >/dev/null";
    ASSERT_EQ(std::system(copy.c_str()), 0);
    EXPECT_FALSE(fs::exists(records + "/runs/sr1/s0/mu0.00/pack"));
    EXPECT_FALSE(fs::exists(records + "/runs/sr1/s0/mu0.00/compress/checkpoint"));
    const std::string args = "--config " + std::string(AGGLO_SOURCE_DIR) +
                             "/data/presets/quick.toml --config " + dir + "/tiny.toml --out " +
                             records;
    const test::AppResult rebuilt = test::run_app("study", args + " --report-only --gnuplot none");
    EXPECT_EQ(rebuilt.exit_code, 0) << rebuilt.output;
    EXPECT_EQ(read_all(records + "/study.csv"), csv_text);
    const test::AppResult skipped = test::run_app("study", args + " --gnuplot none");
    EXPECT_NE(skipped.output.find("(4 already finished)"), std::string::npos) << skipped.output;
    EXPECT_EQ(read_all(records + "/study.csv"), csv_text);
    // A follower still to run, whose leader's records hold no packing: it makes its own, from the
    // group's seed, and compresses to the same bits.
    fs::remove_all(records + "/runs/sr1/s0/mu0.60");
    const test::AppResult follower = test::run_app("study", args + " --gnuplot none");
    EXPECT_NE(follower.output.find("(3 already finished)"), std::string::npos) << follower.output;
    EXPECT_EQ(read_json(records + "/runs/sr1/s0/mu0.60/compress/summary.json")["peak_stress"],
              read_json(runs / "sr1/s0/mu0.60/compress/summary.json")["peak_stress"]);
  }

  // One deleted summary: that point alone runs again (from its final checkpoint).
  fs::remove(runs / "sr2/s0/mu0.60/compress/summary.json");
  const test::AppResult one = test::run_app("study", tiny_args(dir));
  EXPECT_EQ(one.exit_code, ok) << one.output;
  EXPECT_NE(one.output.find("(3 already finished)"), std::string::npos) << one.output;
  EXPECT_NE(one.output.find("sr2/s0/mu0.60 done"), std::string::npos) << one.output;
  const auto after = summary_times(runs);
  for (const char* name : {"sr1/s0/mu0.00", "sr1/s0/mu0.60", "sr2/s0/mu0.00"})
    EXPECT_EQ(after.at(name), times.at(name)) << name;
  EXPECT_TRUE(fs::exists(runs / "sr2/s0/mu0.60/compress/summary.json"));

  // A damaged granule in one run whose compression must be redone: that point fails, is
  // reported, and the others stand.
  write_all(runs / "sr2/s0/mu0.60/granule/granule.xyzr", "# id x y z radius\n1 0 0 zero 1e-6\n");
  fs::remove_all(runs / "sr2/s0/mu0.60/compress");
  const test::AppResult bad = test::run_app("study", tiny_args(dir));
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("sr2/s0/mu0.60 FAILED"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("1 of 4 points failed"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("granule.xyzr"), std::string::npos) << bad.output;
  EXPECT_EQ(read_csv(out / "study.csv").rows.size(), 3u);
  const json failed = read_json(out / "study.json");
  EXPECT_EQ(failed["failed"], json::array({"sr2/s0/mu0.60"}));
  EXPECT_NE(read_all(out / "report.md").find("## Failed points"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Synthetic summaries, rebuilt with --report-only: the aggregates and the trends against numbers
// worked out by hand.

const char* kSynthetic = R"(
[study]
friction = [0.0, 0.4, 1.0]
size_ratio = [1.0, 5.0]
samples = 3
)";

// peak_stress_ratio per (size ratio, friction) for samples 0, 1, 2: rises to mu = 0.4, then
// flat; about doubled at size ratio 5.
const std::map<std::pair<double, double>, std::vector<double>> kRatio = {
    {{1.0, 0.0}, {1.0, 1.2, 1.4}}, {{1.0, 0.4}, {2.0, 2.2, 2.6}}, {{1.0, 1.0}, {2.1, 2.2, 2.3}},
    {{5.0, 0.0}, {2.0, 2.5, 3.0}}, {{5.0, 0.4}, {4.0, 4.4, 4.9}}, {{5.0, 1.0}, {4.1, 4.5, 4.6}}};

void write_synthetic(const fs::path& runs) {
  for (const auto& [key, ratios] : kRatio) {
    const auto [alpha, mu] = key;
    for (int s = 0; s < 3; ++s) {
      const fs::path run = runs / fmt::format("sr{}/s{}/mu{:.2f}", alpha, s, mu);
      const double phi = alpha == 1.0 ? 0.60 + 0.01 * s : 0.66 + 0.01 * s;
      const double z = alpha == 1.0 ? 5.0 + s : 7.0 + s;
      const json summary = {{"peak_found", true},
                            {"peak_stress_ratio", ratios[s]},
                            {"peak_strain", 0.05 + 0.01 * s},
                            {"peak_stress", 1e4 * ratios[s]},
                            {"sigma_c", 1e4},
                            {"packing_fraction", phi},
                            {"wet_coordination", z},
                            {"contact_coordination", z - 1.0},
                            {"particles", 100 + s},
                            {"wall_seconds", 1.5}};
      write_all(run / "compress/summary.json", summary.dump(2));
      // A rise to the peak at strain 0.05, then a smooth decline to three quarters of it.
      std::string series = "step,strain,stress_ratio\n";
      for (int i = 0; i <= 100; ++i) {
        const double e = 0.001 * i;
        const double v = e < 0.05 ? ratios[s] * e / 0.05 : ratios[s] * (1.0 - 5.0 * (e - 0.05));
        series += std::to_string(i);
        series += ',';
        series += std::to_string(e);
        series += ',';
        series += std::to_string(v);
        series += '\n';
      }
      write_all(run / "compress/series.csv", series);
    }
  }
}

TEST(StudyApp, AggregatesAndTrendsOfSyntheticSummaries) {
  const std::string dir = folder("synthetic");
  fs::remove_all(dir);
  write_all(dir + "/grid.toml", kSynthetic);
  const fs::path out = dir + "/study";
  write_synthetic(out / "runs");
  const std::string args =
      "--config " + dir + "/grid.toml --out " + out.string() + " --report-only --gnuplot none";
  const test::AppResult r = test::run_app("study", args);
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const json study = read_json(out / "study.json");
  ASSERT_EQ(study["points"].size(), 6u);
  for (const auto& [key, ratios] : kRatio) {
    const json* p = grid_point(study, key.first, key.second);
    ASSERT_NE(p, nullptr);
    const auto [mean, sd] = mean_std(ratios);
    EXPECT_NEAR((*p)["peak_stress_ratio"]["mean"].get<double>(), mean, 1e-14 * mean);
    EXPECT_NEAR((*p)["peak_stress_ratio"]["std"].get<double>(), sd, 1e-14 * mean);
    EXPECT_EQ((*p)["peak_stress_ratio"]["count"], 3);
    EXPECT_EQ((*p)["runs"], 3);
  }
  // By hand: {1.0, 1.2, 1.4} has mean 1.2 and std 0.2; {2.0, 2.2, 2.6}: mean 2.2666..., std
  // sqrt((0.0711 + 0.0044 + 0.1111) / 2) = 0.30551; Phi at size ratio 1: {0.60, 0.61, 0.62}, std
  // 0.01; Z: {5, 6, 7}, mean 6, std 1.
  const json& p10 = *grid_point(study, 1.0, 0.0);
  EXPECT_NEAR(p10["peak_stress_ratio"]["mean"].get<double>(), 1.2, 1e-12);
  EXPECT_NEAR(p10["peak_stress_ratio"]["std"].get<double>(), 0.2, 1e-12);
  const json& p14 = *grid_point(study, 1.0, 0.4);
  EXPECT_NEAR(p14["peak_stress_ratio"]["mean"].get<double>(), 6.8 / 3.0, 1e-12);
  EXPECT_NEAR(p14["peak_stress_ratio"]["std"].get<double>(), std::sqrt(0.28 / 3.0), 1e-12);
  EXPECT_NEAR(p10["packing_fraction"]["mean"].get<double>(), 0.61, 1e-12);
  EXPECT_NEAR(p10["packing_fraction"]["std"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(p10["wet_coordination"]["mean"].get<double>(), 6.0, 1e-12);
  EXPECT_NEAR(p10["wet_coordination"]["std"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(p10["peak_strain"]["mean"].get<double>(), 0.06, 1e-12);

  // The data built to show every trend of the paper (docs/reproduction.md): Rumpf Phi Z / 2 is 1.83
  // at size ratio 1 and 2.67 at 5; sigma_p/sigma_c at mu = 1 goes from 2.2 to 4.4: ratio 2.0.
  for (const char* id : {"peak", "friction", "size_ratio_strength", "size_ratio_doubling",
                         "size_ratio_structure", "rumpf"})
    EXPECT_EQ(verdict(study, id), "holds") << id << "\n" << study["trends"].dump(2);

  // study.csv: 18 rows, seeds shared across friction within a (size ratio, sample) and distinct
  // between samples.
  const Csv csv = read_csv(out / "study.csv");
  ASSERT_EQ(csv.rows.size(), 18u);
  std::map<std::string, std::string> seeds;
  for (const auto& row : csv.rows) {
    const std::string group = row.at("size_ratio") + "/" + row.at("sample");
    if (seeds.count(group)) {
      EXPECT_EQ(seeds[group], row.at("seed")) << group;
    }
    seeds[group] = row.at("seed");
  }
  EXPECT_EQ(seeds.size(), 6u);
  EXPECT_NE(seeds["1/0"], seeds["1/1"]);
  EXPECT_NE(seeds["1/0"], seeds["5/0"]);

  // The same data with the strength still rising above mu = 0.4 at size ratio 5: that trend
  // fails, the others still hold.
  json s = read_json(out / "runs/sr5/s1/mu1.00/compress/summary.json");
  s["peak_stress_ratio"] = 9.0;
  write_all(out / "runs/sr5/s1/mu1.00/compress/summary.json", s.dump());
  ASSERT_EQ(test::run_app("study", args).exit_code, 0);
  const json changed = read_json(out / "study.json");
  EXPECT_EQ(verdict(changed, "friction"), "does not hold");
  EXPECT_EQ(verdict(changed, "size_ratio_structure"), "holds");
  EXPECT_NE(read_all(out / "report.md").find("does not level off"), std::string::npos);

  // One sample missing: counted out of the aggregate, reported, exit 1.
  fs::remove(out / "runs/sr1/s2/mu0.00/compress/summary.json");
  const test::AppResult missing = test::run_app("study", args);
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  EXPECT_NE(missing.output.find("sr1/s2/mu0.00"), std::string::npos) << missing.output;
  const json partial = read_json(out / "study.json");
  EXPECT_EQ((*grid_point(partial, 1.0, 0.0))["peak_stress_ratio"]["count"], 2);
  EXPECT_NEAR((*grid_point(partial, 1.0, 0.0))["peak_stress_ratio"]["mean"].get<double>(), 1.1,
              1e-12);
  EXPECT_NEAR((*grid_point(partial, 1.0, 0.0))["peak_stress_ratio"]["std"].get<double>(),
              std::sqrt(0.02), 1e-12);
}

// The error bars of Figs. 4 and 5 are standard errors, sd / sqrt(n), worked out here from the
// synthetic samples; Fig. 5 shows the highest friction measured at every size ratio, so a grid
// still being filled (size ratio 5 not yet run at mu = 1) shows mu = 0.4 whole.
// The rows of numbers of a figure's .dat file (comments and blank lines skipped).
std::vector<std::vector<double>> numbers_of(const fs::path& path) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(read_all(path));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::vector<double> row;
    for (double v; words >> v;)
      row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

TEST(StudyApp, FiguresShowStandardErrorsAndTheWholeSizeRatioCurve) {
  const std::string dir = folder("figures");
  fs::remove_all(dir);
  write_all(dir + "/grid.toml", kSynthetic);
  const fs::path out = dir + "/study";
  write_synthetic(out / "runs");
  const std::string args =
      "--config " + dir + "/grid.toml --out " + out.string() + " --report-only --gnuplot none";
  ASSERT_EQ(test::run_app("study", args).exit_code, 0);
  EXPECT_NE(read_all(out / "fig5_size_ratio.dat").find("# friction 1:"), std::string::npos);

  // Fig. 4: friction, mean, sd, count, standard error; the size-ratio-1 block first.
  const auto fig4 = numbers_of(out / "fig4_peak_vs_friction.dat");
  ASSERT_EQ(fig4.size(), 6u);
  for (const auto& row : fig4)
    ASSERT_EQ(row.size(), 5u);
  EXPECT_NEAR(fig4[0][4], 0.2 / std::sqrt(3.0), 1e-12);                    // {1.0, 1.2, 1.4}
  EXPECT_NEAR(fig4[1][4], std::sqrt(0.28 / 3.0) / std::sqrt(3.0), 1e-12);  // {2.0, 2.2, 2.6}
  EXPECT_NEAR(fig4[2][4], 0.1 / std::sqrt(3.0), 1e-12);                    // {2.1, 2.2, 2.3}

  // Size ratio 5 not run at mu = 1: Fig. 5 falls back to mu = 0.4, both size ratios. The report
  // still comes, with exit code 1 for the points not run.
  for (int s = 0; s < 3; ++s)
    fs::remove_all(out / "runs" / fmt::format("sr5/s{}/mu1.00", s));
  ASSERT_EQ(test::run_app("study", args).exit_code, 1);
  const std::string fig5_text = read_all(out / "fig5_size_ratio.dat");
  EXPECT_NE(fig5_text.find("# friction 0.4:"), std::string::npos) << fig5_text;
  const auto fig5 = numbers_of(out / "fig5_size_ratio.dat");
  ASSERT_EQ(fig5.size(), 2u);
  ASSERT_EQ(fig5[0].size(), 8u);
  EXPECT_EQ(fig5[0][0], 1.0);
  EXPECT_NEAR(fig5[0][1], 6.8 / 3.0, 1e-12);
  EXPECT_NEAR(fig5[0][2], std::sqrt(0.28 / 3.0) / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(fig5[0][4], 0.01 / std::sqrt(3.0), 1e-12);  // Phi {0.60, 0.61, 0.62}
  EXPECT_NEAR(fig5[0][6], 1.0 / std::sqrt(3.0), 1e-12);   // Z {5, 6, 7}
  EXPECT_EQ(fig5[1][0], 5.0);
  EXPECT_NEAR(fig5[1][1], 13.3 / 3.0, 1e-12);  // {4.0, 4.4, 4.9}
  EXPECT_EQ(read_all(out / "fig5_size_ratio.gp").find("volume mean"), std::string::npos)
      << "panel (a) under both means, with summaries that have neither";

  // Summaries that report sigma_p/sigma_c under both mean radii (the number mean the study's
  // own, the volume mean 1.5 times it at size ratio 5): panel (a) shows both, from four more
  // columns.
  for (const auto& [key, ratios] : kRatio) {
    const auto [alpha, mu] = key;
    for (int s = 0; s < 3; ++s) {
      const fs::path summary =
          out / "runs" / fmt::format("sr{}/s{}/mu{:.2f}", alpha, s, mu) / "compress/summary.json";
      if (!fs::exists(summary)) continue;
      json j = read_json(summary);
      j["peak_stress_ratio_number"] = ratios[s];
      j["peak_stress_ratio_volume"] = (alpha == 5.0 ? 1.5 : 1.0) * ratios[s];
      write_all(summary, j.dump(2));
    }
  }
  ASSERT_EQ(test::run_app("study", args).exit_code, 1);
  const auto both = numbers_of(out / "fig5_size_ratio.dat");
  ASSERT_EQ(both.size(), 2u);
  ASSERT_EQ(both[1].size(), 12u);
  EXPECT_NEAR(both[1][8], 13.3 / 3.0, 1e-12);  // number mean, {4.0, 4.4, 4.9}
  EXPECT_NEAR(both[1][9], std::sqrt(0.61 / 3.0) / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(both[1][10], 1.5 * 13.3 / 3.0, 1e-12);  // volume mean
  EXPECT_NEAR(both[1][11], 1.5 * std::sqrt(0.61 / 3.0) / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(both[0][10], both[0][8], 1e-15) << "size ratio 1: the two means are one";
  const std::string gp = read_all(out / "fig5_size_ratio.gp");
  EXPECT_NE(gp.find("using 1:9:10"), std::string::npos) << gp;
  EXPECT_NE(gp.find("using 1:11:12"), std::string::npos) << gp;
}

// A study over liquid amounts (study.liquid): one folder of results an amount, every run in the
// top study.csv, and each trend judged under both mean radii. Synthetic summaries: under the
// number mean sigma_p/sigma_c stays at 1 from size ratio 1 to 5, under the volume mean it goes
// from 1 to 1.9 ("nearly doubled"); the debonding-distance runs are 1.2 times stronger.
TEST(StudyApp, LiquidAmountsEachGetTheirResultsAndEveryConventionIsJudged) {
  const std::string dir = folder("liquids");
  fs::remove_all(dir);
  write_all(dir + "/grid.toml", R"([study]
friction = [0.4, 1.0]
size_ratio = [1.0, 5.0]
samples = 2
liquid = ["volume_ratio=0.018", "debonding_distance=0.1"]
)");
  const fs::path out = dir + "/study";
  for (const double alpha : {1.0, 5.0})
    for (int s = 0; s < 2; ++s)
      for (const auto& [label, factor] : {std::pair{"vr0.018", 1.0}, std::pair{"dd0.1", 1.2}})
        for (const double mu : {0.4, 1.0}) {
          const fs::path run = out / fmt::format("runs/sr{}/s{}/{}/mu{:.2f}", alpha, s, label, mu);
          const double number = factor * (1.0 + 0.01 * s);
          const double volume = alpha == 1.0 ? number : 1.9 * number;
          const json summary = {{"peak_found", true},
                                {"peak_stress_ratio", number},
                                {"peak_stress_ratio_number", number},
                                {"peak_stress_ratio_volume", volume},
                                {"peak_strain", 0.05},
                                {"peak_stress", 1e4 * number},
                                {"packing_fraction", alpha == 1.0 ? 0.62 : 0.66},
                                {"wet_coordination", alpha == 1.0 ? 6.0 : 6.5},
                                {"wet_coordination_without_rattlers", alpha == 1.0 ? 6.2 : 7.0},
                                {"liquid_volume_ratio", factor * 0.018},
                                {"wall_seconds", 1.0}};
          write_all(run / "compress/summary.json", summary.dump(2));
        }
  const test::AppResult r =
      test::run_app("study", "--config " + dir + "/grid.toml --out " + out.string() +
                                 " --report-only --gnuplot none");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const Csv csv = read_csv(out / "study.csv");
  ASSERT_EQ(csv.rows.size(), 16u);
  std::map<std::string, int> per_amount;
  for (const auto& row : csv.rows)
    ++per_amount[row.at("liquid")];
  EXPECT_EQ(per_amount, (std::map<std::string, int>{{"dd0.1", 8}, {"vr0.018", 8}}));

  const auto doubling = [](const json& study, const std::string& ratio_field) {
    for (const json& c : study["trends_under_each_convention"])
      if (c["stress_ratio"] == ratio_field && c["wet_coordination"] == "wet_coordination")
        for (const json& t : c["trends"])
          if (t["id"] == "size_ratio_doubling") return t["verdict"].get<std::string>();
    return std::string("(missing)");
  };
  for (const char* label : {"vr0.018", "dd0.1"}) {
    const json study = read_json(out / label / "study.json");
    ASSERT_EQ(study["points"].size(), 4u) << label;
    const json* p = grid_point(study, 5.0, 1.0);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ((*p)["runs"], 2) << label;
    EXPECT_EQ(doubling(study, "peak_stress_ratio_number"), "does not hold") << label;
    EXPECT_EQ(doubling(study, "peak_stress_ratio_volume"), "holds") << label;
    // Z without rattlers rises with the size ratio here as Z does: structure holds both ways.
    EXPECT_EQ(verdict(study, "size_ratio_structure"), "holds") << label;
  }
  const json dd = read_json(out / "dd0.1/study.json");
  EXPECT_NEAR((*grid_point(dd, 1.0, 0.4))["peak_stress_ratio"]["mean"].get<double>(), 1.2 * 1.005,
              1e-12);
  const std::string report = read_all(out / "report.md");
  for (const char* text : {"| vr0.018 | dd0.1 |", "peak_stress_ratio_volume, wet_coordination",
                           "debonding_distance=0.1"})
    EXPECT_NE(report.find(text), std::string::npos) << text << "\n" << report;
}

TEST(StudyApp, MissingGnuplotIsReportedAndTablesAreStillWritten) {
  const std::string dir = folder("gnuplot");
  fs::remove_all(dir);
  write_all(dir + "/grid.toml", kSynthetic);
  const fs::path out = dir + "/study";
  write_synthetic(out / "runs");
  const std::string args =
      "--config " + dir + "/grid.toml --out " + out.string() + " --report-only";

  const test::AppResult r = test::run_app("study", args + " --gnuplot /nonexistent/gnuplot");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("gnuplot not found"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gnuplot-nox"), std::string::npos) << r.output;
  for (const char* file : {"study.csv", "study.json", "report.md", "fig3_stress_strain.dat",
                           "fig4_peak_vs_friction.gp", "fig5_size_ratio.gp"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  EXPECT_FALSE(fs::exists(out / "fig4_peak_vs_friction.png"));
  EXPECT_NE(read_all(out / "report.md").find("Some pictures are missing"), std::string::npos);

  // Turned off on purpose: not a failure.
  EXPECT_EQ(test::run_app("study", args + " --gnuplot none").exit_code, 0);

  if (!has_gnuplot()) {
    GTEST_SKIP() << "gnuplot is not on PATH: drawing the figures is not checked";
  }
  const test::AppResult drawn = test::run_app("study", args);
  EXPECT_EQ(drawn.exit_code, 0) << drawn.output;
  for (const char* fig : {"fig3_stress_strain", "fig4_peak_vs_friction", "fig5_size_ratio"})
    EXPECT_TRUE(is_png(out / (std::string(fig) + ".png"))) << fig;
  EXPECT_FALSE(fs::exists(out / "fig3_stress_strain.png.partial"));
}

TEST(StudyApp, BadGridIsRefusedBeforeAnyRun) {
  const std::string dir = folder("bad");
  fs::remove_all(dir);
  struct Case {
    std::string set, expect;
  } cases[] = {
      {"study.friction=[]", "study.friction"},
      {"study.size_ratio=[]", "study.size_ratio"},
      {"study.friction=[0.2,-0.1]", "study.friction"},
      {"study.size_ratio=[1,0.5]", "study.size_ratio"},
      {"study.samples=0", "study.samples"},
      {"study.friction=[0.4,0.4]", "study.friction"},
      {"study.liquid=[\"debonding_distance=0.1\",\"debonding_distance=0.10\"]", "study.liquid"},
      {"'study.variants=[\"run.dt=1e-10\",\"run.dt=1e-10\"]'", "share the run folder name dt1e-10"},
      {"'study.variants=[\"granule.particles=100\"]'", "changes the packing or the granule"},
      // A granule its packing cannot hold one d_max from the walls: known before packing.
      {"pack.particles=600 --set granule.particles=150 --set study.size_ratio=[1,2]",
       "set pack.particles to at least"},
  };
  for (const Case& c : cases) {
    const test::AppResult r =
        test::run_app("study", "--config " + std::string(AGGLO_SOURCE_DIR) +
                                   "/data/presets/quick.toml --set " + c.set + " --out " + dir);
    EXPECT_EQ(r.exit_code, 2) << c.set << "\n" << r.output;
    EXPECT_NE(r.output.find("agglo-study: error:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir)) << "nothing written for " << c.set;
  }
}

// A convergence study on synthetic summaries: folder names, the paired changes and verdicts
// against numbers worked out by hand, study.json's rows and the figure's data.
TEST(StudyApp, VariantsAreComparedWithTheirBaseOnTheSameGranules) {
  const std::string dir = folder("variants");
  fs::remove_all(dir);
  write_all(dir + "/grid.toml", R"([study]
friction = [0.4]
size_ratio = [1.0]
samples = 2
variants = ["compress.inertial_number=1e-2", "run.spring_safety=0.05",
            "contact.damping_ratio=0.5 run.spring_safety=0.2"]
)");
  const fs::path out = dir + "/study";
  // sigma_p/sigma_c per sample: base 1.0 and 1.2 (sd 0.1414, 12.86 % of the mean 1.1); the
  // fast loading 30 % higher on both granules (beyond); the smaller step +2 % and 0 % (within).
  const std::map<std::string, std::pair<double, double>> values = {
      {"base", {1.0, 1.2}},
      {"inertial_number1e-2", {1.3, 1.56}},
      {"spring_safety0.05", {1.02, 1.2}},
      {"damping_ratio0.5+spring_safety0.2", {1.0, 1.2}}};
  for (const auto& [label, v] : values)
    for (int s = 0; s < 2; ++s) {
      const double x = s == 0 ? v.first : v.second;
      const json summary = {{"peak_found", true},
                            {"peak_stress_ratio", x},
                            {"peak_strain", 0.05},
                            {"peak_stress", 1e4 * x},
                            {"packing_fraction", 0.62},
                            {"wet_coordination", 6.0},
                            {"dt", 1e-9},
                            {"steps", 1000},
                            {"wall_seconds", 2.0}};
      write_all(out / fmt::format("runs/sr1/s{}/{}/mu0.40/compress/summary.json", s, label),
                summary.dump(2));
    }
  const test::AppResult r =
      test::run_app("study", "--config " + dir + "/grid.toml --out " + out.string() +
                                 " --report-only --gnuplot none");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("beyond scatter:  size ratio 1, mu 0.4: inertial_number1e-2"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("within scatter:  size ratio 1, mu 0.4: spring_safety0.05"),
            std::string::npos)
      << r.output;

  const json study = read_json(out / "study.json");
  std::map<std::string, json> rows;
  for (const json& row : study["convergence"]["rows"])
    rows[row["condition"]] = row;
  ASSERT_EQ(rows.size(), 4u) << study.dump(2);
  const double scatter = std::sqrt(0.02) / 1.1;
  EXPECT_EQ(rows["base"]["verdict"], "base");
  EXPECT_NEAR(rows["base"]["base_scatter"].get<double>(), scatter, 1e-12);
  EXPECT_NEAR(rows["inertial_number1e-2"]["paired_change"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(rows["inertial_number1e-2"]["paired_change_std"].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(rows["inertial_number1e-2"]["verdict"], "beyond scatter");
  EXPECT_NEAR(rows["spring_safety0.05"]["paired_change"].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(rows["spring_safety0.05"]["paired_change_std"].get<double>(), std::sqrt(2e-4), 1e-12);
  EXPECT_EQ(rows["spring_safety0.05"]["verdict"], "within scatter");
  EXPECT_EQ(rows["damping_ratio0.5+spring_safety0.2"]["paired_change"].get<double>(), 0.0);
  EXPECT_NEAR(rows["inertial_number1e-2"]["peak_stress_ratio"].get<double>(), 1.43, 1e-12);

  // Each condition has its own results; the top report sets them side by side.
  for (const auto& [label, v] : values)
    EXPECT_TRUE(fs::exists(out / label / "report.md")) << label;
  const std::string report = read_all(out / "report.md");
  EXPECT_NE(report.find("| `inertial_number1e-2` |"), std::string::npos) << report;
  EXPECT_NE(report.find("**beyond scatter**"), std::string::npos) << report;
  EXPECT_NE(report.find("| +30.0 "), std::string::npos) << report;
  // A figure per setting varied alone, with the base at its own value; none for the pair.
  // Rows of "value mean std samples".
  const auto fig = numbers_of(out / "convergence_inertial_number.dat");
  ASSERT_EQ(fig.size(), 2u);
  EXPECT_EQ(fig[0][0], 1e-3);  // the base at its own value, sorted
  EXPECT_NEAR(fig[0][1], 1.1, 1e-12);
  EXPECT_NEAR(fig[0][2], std::sqrt(0.02), 1e-12);
  EXPECT_EQ(fig[0][3], 2);
  EXPECT_EQ(fig[1][0], 1e-2);
  EXPECT_NEAR(fig[1][1], 1.43, 1e-12);
  const auto safety = numbers_of(out / "convergence_spring_safety.dat");
  ASSERT_EQ(safety.size(), 2u);
  EXPECT_EQ(safety[0][0], 0.05);
  EXPECT_NEAR(safety[0][1], 1.11, 1e-12);
  EXPECT_EQ(safety[1][0], 0.1);
  EXPECT_FALSE(fs::exists(out / "convergence_damping_ratio.dat"));
}

// A real variant that the packing reads too (the damping cap) compresses the base's granule, not
// a new one: agglo-run --keep-granule.
TEST(StudyApp, AVariantCompressesTheBaseGranule) {
  const std::string dir = folder("keep");
  fs::remove_all(dir);
  write_all(dir + "/tiny.toml", std::string(kTiny) + R"(
variants = ["contact.damping_ratio=0.5"]
)");
  const std::string args = "--config " + std::string(AGGLO_SOURCE_DIR) +
                           "/data/presets/quick.toml --config " + dir +
                           "/tiny.toml --set study.size_ratio=[2.0] --set study.friction=[0.4] "
                           "--out " +
                           dir + "/study --gnuplot none";
  const test::AppResult r = test::run_app("study", args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path runs = fs::path(dir) / "study/runs/sr2/s0";
  EXPECT_EQ(read_all(runs / "base/mu0.40/granule/granule.xyzr"),
            read_all(runs / "damping_ratio0.5/mu0.40/granule/granule.xyzr"));
  EXPECT_NE(read_all(runs / "damping_ratio0.5/mu0.40/agglo-run.log").find("keeping the granule"),
            std::string::npos);
  const std::string inputs = read_all(runs / "damping_ratio0.5/mu0.40/compress/inputs.toml");
  EXPECT_NE(inputs.find("damping_ratio = 0.5"), std::string::npos) << inputs;
  EXPECT_NE(inputs.find("# the granule kept (--keep-granule), made from:"), std::string::npos);
  const json base = read_json(runs / "base/mu0.40/compress/summary.json");
  const json variant = read_json(runs / "damping_ratio0.5/mu0.40/compress/summary.json");
  EXPECT_EQ(base["particles"], variant["particles"]);
  EXPECT_GT(variant["dt"].get<double>(), base["dt"].get<double>()) << "the cap lifts the step";

  // Rerun: nothing runs again.
  const auto before = fs::last_write_time(runs / "damping_ratio0.5/mu0.40/compress/summary.json");
  ASSERT_EQ(test::run_app("study", args).exit_code, 0);
  EXPECT_EQ(fs::last_write_time(runs / "damping_ratio0.5/mu0.40/compress/summary.json"), before);

  // agglo-run --keep-granule without a granule says what is missing.
  const test::AppResult alone =
      test::run_app("run", "--config " + std::string(AGGLO_SOURCE_DIR) +
                               "/data/presets/quick.toml --keep-granule --out " + dir + "/empty");
  EXPECT_NE(alone.exit_code, 0);
  EXPECT_NE(alone.output.find("--keep-granule"), std::string::npos) << alone.output;
  EXPECT_NE(alone.output.find("no finished granule to keep"), std::string::npos) << alone.output;
}

}  // namespace
}  // namespace agglo
