// The study's aggregation and trend checks called in-process (apps/study is the library
// agglo_study): sample statistics by hand, the per-point aggregates of synthetic summaries, the
// peak test on made-up curves, and the friction and size-ratio trends turning with the numbers.
// (StudyApp.* runs the whole app on synthetic folders.)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "agglo/setup/config.hpp"
#include "grid.hpp"
#include "runner.hpp"
#include "tables.hpp"
#include "trends.hpp"

namespace agglo::study {
namespace {

TEST(StudyParts, StatisticsAreTheSampleMeanAndStandardDeviation) {
  const Stat s = statistics({1.0, 1.2, 1.4});
  EXPECT_NEAR(s.mean, 1.2, 1e-15);
  EXPECT_NEAR(s.std, 0.2, 1e-15);
  EXPECT_EQ(s.count, 3);
  // NaN (a run without a peak) does not count; one value has no spread; none has no mean.
  const Stat with_nan = statistics({2.0, NAN, 4.0});
  EXPECT_EQ(with_nan.count, 2);
  EXPECT_DOUBLE_EQ(with_nan.mean, 3.0);
  EXPECT_DOUBLE_EQ(with_nan.std, std::sqrt(2.0));
  EXPECT_EQ(statistics({5.0}).std, 0.0);
  EXPECT_TRUE(std::isnan(statistics({}).mean));
  EXPECT_EQ(statistics({}).count, 0);
}

// A grid of 2 size ratios x 3 frictions x 3 samples and one summary a point: sigma_p/sigma_c
// from `ratio`, a peak at strain 0.05 then a smooth decline to three quarters of it.
struct Synthetic {
  Grid grid;
  std::vector<RunRecord> runs;
};

Synthetic synthetic(const std::map<std::pair<double, double>, std::vector<double>>& ratio) {
  Config c;
  c.study.friction = {0.0, 0.4, 1.0};
  c.study.size_ratio = {1.0, 5.0};
  c.study.samples = 3;
  Synthetic s{make_grid(c), {}};
  for (const Point& p : s.grid.points) {
    RunRecord r;
    r.point = &p;
    const double value = ratio.at({p.size_ratio, p.friction})[p.sample];
    const double z = p.size_ratio == 1.0 ? 5.0 + p.sample : 7.0 + p.sample;
    r.summary = {{"peak_found", true},
                 {"peak_stress_ratio", value},
                 {"peak_strain", 0.05},
                 {"packing_fraction", p.size_ratio == 1.0 ? 0.60 : 0.66},
                 {"wet_coordination", z}};
    r.typed = RunSummary::from_json(r.summary);
    for (int i = 0; i <= 100; ++i) {
      const double e = 0.001 * i;
      r.strain.push_back(e);
      r.stress_ratio.push_back(e < 0.05 ? value * e / 0.05 : value * (1.0 - 5.0 * (e - 0.05)));
    }
    s.runs.push_back(r);
  }
  return s;
}

// Rises to mu = 0.4 then flat; nearly doubled at size ratio 5.
const std::map<std::pair<double, double>, std::vector<double>> kPaperLike = {
    {{1.0, 0.0}, {1.0, 1.2, 1.4}}, {{1.0, 0.4}, {2.0, 2.2, 2.6}}, {{1.0, 1.0}, {2.1, 2.2, 2.3}},
    {{5.0, 0.0}, {2.0, 2.5, 3.0}}, {{5.0, 0.4}, {4.0, 4.4, 4.9}}, {{5.0, 1.0}, {4.1, 4.5, 4.6}}};

const Trend& trend(const std::vector<Trend>& trends, const std::string& id) {
  for (const Trend& t : trends)
    if (t.id == id) return t;
  throw std::out_of_range(id);
}

TEST(StudyParts, AggregatesArePerPointOverSamples) {
  const Synthetic s = synthetic(kPaperLike);
  const std::vector<GridPoint> points = aggregate(s.grid, s.runs);
  ASSERT_EQ(points.size(), 6u);
  for (const GridPoint& g : points) {
    EXPECT_EQ(g.runs, 3);
    EXPECT_EQ(g.peaks_found, 3);
    const std::vector<double>& v = kPaperLike.at({g.size_ratio, g.friction});
    const double mean = (v[0] + v[1] + v[2]) / 3.0;
    double ss = 0;
    for (double x : v)
      ss += (x - mean) * (x - mean);
    EXPECT_NEAR(g.at("peak_stress_ratio").mean, mean, 1e-14);
    EXPECT_NEAR(g.at("peak_stress_ratio").std, std::sqrt(ss / 2.0), 1e-14);
    EXPECT_NEAR(g.at("wet_coordination").mean, g.size_ratio == 1.0 ? 6.0 : 8.0, 1e-14);
  }
}

TEST(StudyParts, ThePeakTestWantsARiseAndASmoothDecline) {
  RunRecord r;
  r.summary = {{"peak_found", true}};
  r.typed.peak_found = true;
  for (int i = 0; i <= 100; ++i) {
    const double e = 0.002 * i;
    r.strain.push_back(e);
    r.stress_ratio.push_back(e < 0.1 ? e / 0.1 : 1.0 - 2.0 * (e - 0.1));
  }
  EXPECT_TRUE(well_defined_peak(r));
  // A fall of half the peak within 0.004 of strain is sudden, not a decline.
  RunRecord sudden = r;
  for (std::size_t i = 0; i < sudden.strain.size(); ++i)
    if (sudden.strain[i] > 0.101) sudden.stress_ratio[i] = 0.5;
  EXPECT_FALSE(well_defined_peak(sudden));
  // Still rising at the end: no peak.
  RunRecord rising = r;
  for (std::size_t i = 0; i < rising.strain.size(); ++i)
    rising.stress_ratio[i] = rising.strain[i];
  rising.typed.peak_found = false;
  EXPECT_FALSE(well_defined_peak(rising));
}

TEST(StudyParts, TheTrendsTurnWithTheNumbers) {
  {
    const Synthetic s = synthetic(kPaperLike);
    const std::vector<Trend> trends = check_trends(s.grid, aggregate(s.grid, s.runs), s.runs);
    for (const char* id : {"peak", "friction", "size_ratio_strength", "size_ratio_doubling"})
      EXPECT_EQ(trend(trends, id).verdict, Trend::Verdict::holds) << id;
  }
  // Still rising steeply above mu = 0.4 at both size ratios: the strength does not level off.
  auto rising = kPaperLike;
  rising[{1.0, 1.0}] = {4.0, 4.2, 4.4};
  rising[{5.0, 1.0}] = {8.0, 8.4, 8.8};
  {
    const Synthetic s = synthetic(rising);
    const std::vector<Trend> trends = check_trends(s.grid, aggregate(s.grid, s.runs), s.runs);
    EXPECT_EQ(trend(trends, "friction").verdict, Trend::Verdict::fails);
  }
  // The same strength at both size ratios: not "nearly doubled".
  auto equal = kPaperLike;
  for (double mu : {0.0, 0.4, 1.0})
    equal[{5.0, mu}] = equal[{1.0, mu}];
  {
    const Synthetic s = synthetic(equal);
    const std::vector<Trend> trends = check_trends(s.grid, aggregate(s.grid, s.runs), s.runs);
    EXPECT_EQ(trend(trends, "size_ratio_doubling").verdict, Trend::Verdict::fails);
    EXPECT_EQ(trend(trends, "size_ratio_strength").verdict, Trend::Verdict::fails);
  }
}

// The one type of summary.json: what the writer puts is what a reader gets, field for field, and
// a reader given an older or damaged file gets defaults, not an exception.
TEST(StudyParts, RunSummaryRoundTripsAndReadsLeniently) {
  RunSummary s;
  s.peak_found = true;
  double v = 1.0;
  for (const auto& [name, field] : RunSummary::kNumbers)
    s.*field = (v += 0.25);
  s.particles = 2000;
  s.steps = 123456789012ULL;
  s.lost_bonds = 3;
  s.threads = 2;
  s.mean_radius_convention = "number";
  s.liquid = {{"amount", "debonding_distance"}, {"bonds_at_activation", 7966}};
  const nlohmann::json j = s.to_json();
  EXPECT_EQ(j.at("liquid_bonds_at_activation"), 7966);
  EXPECT_EQ(j.at("peak_stress_ratio"), s.peak_stress_ratio);
  const RunSummary back = RunSummary::from_json(j);
  EXPECT_EQ(back.to_json(), j);
  EXPECT_EQ(back.steps, s.steps);
  EXPECT_EQ(back.liquid, s.liquid);
  // Missing and mistyped fields read as their defaults.
  const RunSummary partial =
      RunSummary::from_json({{"peak_found", "yes"}, {"peak_strain", "0.1"}, {"particles", -1}});
  EXPECT_FALSE(partial.peak_found);
  EXPECT_TRUE(std::isnan(partial.peak_strain));
  EXPECT_TRUE(std::isnan(partial.peak_stress_ratio));
  EXPECT_EQ(partial.particles, 0u);
  EXPECT_FALSE(RunSummary::from_json(nlohmann::json::array()).peak_found);
}

// A point's configuration file (study_point.toml, the file its agglo-run reads) reads as the
// committed records of earlier versions do, its [study] section included, whatever the defaults
// of study.jobs and study.threads_per_job have become since. (Whether finished stages are reused
// is RunApp.StagesFinishedByAnEarlierBuildAreReused's.)
TEST(StudyParts, APointsStudySectionReadsAsTheCommittedRecordsDo) {
  const std::string record_path =
      std::string(AGGLO_SOURCE_DIR) +
      "/docs/reproduction/paper-grid/runs/sr1/s0/mu0.40/study_point.toml";
  std::ifstream in(record_path);
  ASSERT_TRUE(in) << record_path;
  std::stringstream record;
  record << in.rdbuf();
  const auto study_section = [](const std::string& text) {
    const std::size_t from = text.find("\n[study]\n");
    const std::size_t to = text.find("\n[", from + 1);
    return from == std::string::npos ? std::string() : text.substr(from, to - from);
  };
  Config config;
  config.study.friction = {0.4};
  config.study.size_ratio = {1.0};
  const Grid grid = make_grid(config);
  const std::string written = to_toml(point_config(config, grid.points.at(0)));
  ASSERT_FALSE(study_section(record.str()).empty());
  EXPECT_EQ(study_section(written), study_section(record.str()));
  EXPECT_NE(written.find("jobs = 1\nthreads_per_job = 1\n"), std::string::npos) << written;
}

// Whose packing and granule each point takes when a study resumes into committed records (which
// keep summaries but no stages): a group packs once, by its first point still to run, and the
// rest of the group copies from it; a leader that has its stages stays the source.
TEST(StudyParts, AGroupResumedFromRecordsPacksOnce) {
  namespace fs = std::filesystem;
  const fs::path runs = fs::path(::testing::TempDir()) / "agglo_stage_sources";
  fs::remove_all(runs);
  Config c;
  c.study.friction = {0.0, 0.4, 0.8, 1.0};
  c.study.size_ratio = {1.0, 5.0};
  c.study.samples = 2;
  const Grid grid = make_grid(c);
  const auto index = [&grid](const std::string& name) {
    for (const Point& p : grid.points)
      if (p.name == name) return p.index;
    ADD_FAILURE() << "no point " << name;
    return std::size_t{0};
  };
  const auto touch = [&runs](const std::string& name, const std::string& file,
                             const std::string& text = "x") {
    fs::create_directories((runs / name / file).parent_path());
    std::ofstream(runs / name / file) << text;
  };
  const auto finish = [&](const std::string& name) { touch(name, "compress/summary.json"); };
  const auto give_stages = [&](const std::string& name, const std::string& text) {
    touch(name, "pack/inputs.toml", text);
    touch(name, "granule/inputs.toml", text);
    touch(name, "granule/granule.xyzr", text);
  };
  // sr1/s0: records of mu 0 and 0.4 without stages, mu 0.8 and 1 to run.
  finish("sr1/s0/mu0.00");
  finish("sr1/s0/mu0.40");
  // sr1/s1: every point finished from records: nothing to run, the leader stays.
  for (const char* mu : {"mu0.00", "mu0.40", "mu0.80", "mu1.00"})
    finish(std::string("sr1/s1/") + mu);
  // sr5/s0: a leader that ran here and kept its stages.
  finish("sr5/s0/mu0.00");
  give_stages("sr5/s0/mu0.00", "leader");
  // sr5/s1: records of mu 0, and mu 1 that packed in an earlier, interrupted invocation.
  finish("sr5/s1/mu0.00");
  give_stages("sr5/s1/mu1.00", "late");

  const std::vector<std::size_t> source = stage_sources(grid, runs);
  ASSERT_EQ(source.size(), grid.points.size());
  for (const char* mu : {"mu0.00", "mu0.40", "mu0.80", "mu1.00"}) {
    EXPECT_EQ(source[index(std::string("sr1/s0/") + mu)], index("sr1/s0/mu0.80")) << mu;
    EXPECT_EQ(source[index(std::string("sr1/s1/") + mu)], index("sr1/s1/mu0.00")) << mu;
    EXPECT_EQ(source[index(std::string("sr5/s0/") + mu)], index("sr5/s0/mu0.00")) << mu;
    EXPECT_EQ(source[index(std::string("sr5/s1/") + mu)], index("sr5/s1/mu1.00")) << mu;
  }

  // The source makes its own stages; a follower waits for them, then gets a copy.
  const Point& maker = grid.points[index("sr1/s0/mu0.80")];
  const Point& follower = grid.points[index("sr1/s0/mu1.00")];
  EXPECT_EQ(ready_point(runs, maker, maker), "");
  EXPECT_NE(ready_point(runs, follower, maker).find("not run"), std::string::npos);
  give_stages("sr1/s0/mu0.80", "made once");
  EXPECT_EQ(ready_point(runs, follower, maker), "");
  std::ifstream copied(runs / "sr1/s0/mu1.00/granule/granule.xyzr");
  std::string text;
  std::getline(copied, text);
  EXPECT_EQ(text, "made once");
  // Once it has its stages the same point is still the group's source.
  EXPECT_EQ(stage_sources(grid, runs)[index("sr1/s0/mu0.40")], index("sr1/s0/mu0.80"));
  fs::remove_all(runs);

  // A variant compresses its base's granule (agglo-run --keep-granule) and cannot make one: it is
  // never chosen, even as the group's first point still to run.
  Config v = c;
  v.study.size_ratio = {1.0};
  v.study.samples = 1;
  v.study.friction = {0.0, 0.4};
  v.study.variants = {"run.spring_safety=0.05"};
  const Grid with_variant = make_grid(v);
  std::size_t base_lo = 0, base_hi = 0, variant_lo = 0;
  for (const Point& p : with_variant.points) {
    if (!p.keeps_granule() && p.friction == 0.0) base_lo = p.index;
    if (!p.keeps_granule() && p.friction == 0.4) base_hi = p.index;
    if (p.keeps_granule() && p.friction == 0.0) variant_lo = p.index;
  }
  ASSERT_TRUE(with_variant.points[variant_lo].keeps_granule());
  ASSERT_LT(base_hi, variant_lo) << "the base's points come first in a group";
  finish(with_variant.points[base_lo].name);
  std::vector<std::size_t> got = stage_sources(with_variant, runs);
  for (const Point& p : with_variant.points)
    EXPECT_EQ(got[p.index], base_hi) << p.name;
  finish(with_variant.points[base_hi].name);
  got = stage_sources(with_variant, runs);
  for (const Point& p : with_variant.points)
    EXPECT_EQ(got[p.index], base_lo) << p.name;
  fs::remove_all(runs);
}

}  // namespace
}  // namespace agglo::study
