// A study of impacts (study.impact_velocity, study.impact_angle; docs/studies.md#impact-studies):
// the grid's points and folders, the velocity of half damage against the log-linear interpolation
// worked out by hand, and a real tiny study end to end: every point an impact of the granules its
// group shares, study.csv one row a run, study.json's means those of the runs' own summaries, the
// report and the picture, a second run that runs nothing, the estimate's impact rows, and bad
// lists refused by name before anything is written.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/setup/config.hpp"
#include "app_runner.hpp"
#include "files.hpp"
#include "grid.hpp"
#include "impacts.hpp"

namespace agglo::study {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Config impact_grid(std::vector<double> velocities, std::vector<double> angles) {
  Config c;
  c.study.friction = {0.4};
  c.study.size_ratio = {1.0, 5.0};
  c.study.samples = 2;
  c.study.impact_velocity = std::move(velocities);
  c.study.impact_angle = std::move(angles);
  return c;
}

TEST(ImpactStudy, EveryGranuleIsThrownAtEveryVelocityAndAngle) {
  const Grid grid = make_grid(impact_grid({0.5, 5.0}, {0.0, 30.0}));
  ASSERT_TRUE(grid.impacts());
  ASSERT_EQ(grid.points.size(), 2u * 2u * 2u * 2u);  // size ratios x samples x velocities x angles
  std::set<std::string> names;
  for (const Point& p : grid.points) {
    EXPECT_TRUE(p.impact);
    EXPECT_EQ(p.summary_file(), "impact/summary.json");
    names.insert(p.name);
    // The group (size ratio, sample) shares its leader's packing and granule.
    const Point& leader = grid.points[p.leader];
    EXPECT_EQ(leader.size_ratio, p.size_ratio);
    EXPECT_EQ(leader.sample, p.sample);
    EXPECT_EQ(leader.seed, p.seed);
    const Config c = point_config(impact_grid({0.5, 5.0}, {0.0, 30.0}), p);
    EXPECT_EQ(c.run.experiment, Experiment::impact);
    EXPECT_EQ(c.impact.velocity, p.impact_velocity);
    EXPECT_EQ(c.impact.angle, p.impact_angle);
  }
  EXPECT_EQ(names.size(), grid.points.size());
  EXPECT_TRUE(names.count("sr5/s1/mu0.40/v0.5-a30")) << *names.begin();
  // One list given: the other is the [impact] section's.
  Config only_velocity = impact_grid({2.0}, {});
  only_velocity.impact.angle = 45.0;
  const Grid g = make_grid(only_velocity);
  ASSERT_EQ(g.impact_angles, std::vector<double>{45.0});
  EXPECT_EQ(g.points[0].name, "sr1/s0/mu0.40/v2-a45");
  // A compression study's points are unchanged.
  Config compression = impact_grid({}, {});
  const Grid plain = make_grid(compression);
  EXPECT_FALSE(plain.impacts());
  EXPECT_EQ(plain.points[0].name, "sr1/s0/mu0.40");
  EXPECT_EQ(plain.points[0].summary_file(), "compress/summary.json");
  // Impacts sweep no liquid amounts or variants, and two values with one folder are refused.
  Config with_liquid = impact_grid({1.0}, {});
  with_liquid.study.liquid = {"volume_ratio=0.02"};
  EXPECT_THROW(make_grid(with_liquid), InputError);
  EXPECT_THROW(make_grid(impact_grid({1.0, 1.0}, {})), InputError);
}

TEST(ImpactStudy, HalfDamageIsInterpolatedInTheLogarithmOfTheVelocity) {
  // Damage 0.2 at 1 m/s and 0.8 at 10 m/s: halfway in log v, sqrt(10) m/s.
  HalfDamage h = damage_velocity({10.0, 1.0, 100.0}, {0.8, 0.2, 0.95});
  ASSERT_TRUE(h.velocity);
  EXPECT_NEAR(*h.velocity, std::sqrt(10.0), 1e-12);
  // A quarter of the way: 0.35 between 0.2 and 0.8, v = 10^(1/4).
  h = damage_velocity({1.0, 10.0}, {0.2, 0.8}, 0.35);
  ASSERT_TRUE(h.velocity);
  EXPECT_NEAR(*h.velocity, std::pow(10.0, 0.25), 1e-12);
  // The first crossing counts (a noisy curve may cross again).
  h = damage_velocity({1, 2, 4, 8}, {0.1, 0.6, 0.4, 0.9});
  ASSERT_TRUE(h.velocity);
  EXPECT_GT(*h.velocity, 1.0);
  EXPECT_LT(*h.velocity, 2.0);
  // Reached at the smallest velocity, never reached, too few values: unset, with the reason.
  h = damage_velocity({1.0, 2.0}, {0.6, 0.9});
  EXPECT_FALSE(h.velocity);
  EXPECT_NE(h.note.find("below 1"), std::string::npos) << h.note;
  h = damage_velocity({1.0, 2.0}, {0.1, 0.3});
  EXPECT_FALSE(h.velocity);
  EXPECT_NE(h.note.find("above 2"), std::string::npos) << h.note;
  h = damage_velocity({1.0, 2.0}, {0.1, NAN});
  EXPECT_FALSE(h.velocity);
  EXPECT_NE(h.note.find("fewer than two"), std::string::npos) << h.note;
}

// One size ratio, two granules, three velocities: ~150-particle granules on quick.toml's physics.
const char* kTinyImpacts = R"(
[granule]
particles = 150
[pack]
particles = 1500
[compress]
relax_time = 5e-6
[impact]
quiet_time = 2e-6
[run]
checkpoint_every = 20000
[study]
friction = [0.4]
size_ratio = [1.0]
samples = 2
impact_velocity = [0.5, 20.0, 5.0]
)";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ','))
    cells.push_back(cell);
  return cells;
}

TEST(ImpactStudy, ATinyStudyEndToEnd) {
  const fs::path dir = fs::path(::testing::TempDir()) / "agglo_impact_study";
  fs::remove_all(dir);
  test::write_all(dir / "tiny.toml", kTinyImpacts);
  const std::string args = "--config " + std::string(AGGLO_SOURCE_DIR) +
                           "/data/presets/quick.toml --config " + (dir / "tiny.toml").string() +
                           " --out " + (dir / "study").string() + " --gnuplot none";
  test::AppResult r = test::run_app("study", args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("damage ratio"), std::string::npos) << r.output;

  // study.csv: one row a run, each the run's own summary.
  const fs::path out = dir / "study";
  std::istringstream csv(test::read_all(out / "study.csv"));
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = split(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t k = 0; k < header.size(); ++k)
    column[header[k]] = k;
  ASSERT_TRUE(column.count("damage_ratio") && column.count("impact_velocity")) << line;
  std::map<double, std::vector<double>> damage;  // by velocity
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> cells = split(line);
    const json summary =
        json::parse(test::read_all(out / "runs" / cells[0] / "impact/summary.json"));
    EXPECT_EQ(std::stod(cells[column["damage_ratio"]]), summary["damage_ratio"].get<double>());
    damage[std::stod(cells[column["impact_velocity"]])].push_back(
        summary["damage_ratio"].get<double>());
    ++rows;
  }
  EXPECT_EQ(rows, 6);
  ASSERT_EQ(damage.size(), 3u);

  // study.json: per velocity (ascending) the mean over the two granules, worked out here.
  const json study = json::parse(test::read_all(out / "study.json"));
  EXPECT_EQ(study["experiment"], "impact");
  ASSERT_EQ(study["points"].size(), 3u);
  std::vector<double> velocities, means;
  for (const json& p : study["points"]) {
    const double v = p["impact_velocity"].get<double>();
    const std::vector<double>& d = damage.at(v);
    ASSERT_EQ(d.size(), 2u);
    EXPECT_DOUBLE_EQ(p["damage_ratio"]["mean"].get<double>(), (d[0] + d[1]) / 2) << v;
    EXPECT_EQ(p["damage_ratio"]["count"], 2);
    velocities.push_back(v);
    means.push_back((d[0] + d[1]) / 2);
  }
  EXPECT_EQ(velocities, (std::vector<double>{0.5, 5.0, 20.0}));
  // The granule barely dents at 0.5 m/s and comes apart at 20 m/s.
  EXPECT_LT(means[0], 0.1);
  EXPECT_GT(means[2], 0.5);
  const HalfDamage expected = damage_velocity(velocities, means);
  ASSERT_TRUE(expected.velocity);
  ASSERT_EQ(study["half_damage_velocity"].size(), 1u);
  EXPECT_DOUBLE_EQ(study["half_damage_velocity"][0]["velocity"].get<double>(), *expected.velocity);
  const std::string report = test::read_all(out / "report.md");
  EXPECT_NE(report.find("velocity of half damage"), std::string::npos);
  EXPECT_NE(report.find("disintegration"), std::string::npos) << report;
  EXPECT_TRUE(fs::exists(out / "impact_regime.dat"));
  EXPECT_TRUE(fs::exists(out / "impact_regime.gp"));

  // Run again: every point is found finished, and the tables are the same.
  const std::string before = test::read_all(out / "study.csv");
  r = test::run_app("study", args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("(6 already finished)"), std::string::npos) << r.output;
  EXPECT_EQ(test::read_all(out / "study.csv"), before);

  // The estimate knows impacts: one row a velocity, bounded by impact.duration_max.
  r = test::run_app("study", args + " --estimate");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"impact 0.5 m/s, at most", "impact 5 m/s, at most", "impact 20 m/s"})
    EXPECT_NE(r.output.find(row), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("compress "), std::string::npos) << r.output;

  // The records scripts/study-records keeps rebuild the same table without running anything.
  const fs::path records = dir / "records";
  ASSERT_EQ(std::system(("'" + std::string(AGGLO_SOURCE_DIR) + "/scripts/study-records' '" +
                         out.string() + "' '" + records.string() + "' > /dev/null")
                            .c_str()),
            0);
  EXPECT_FALSE(fs::exists(records / "runs/sr1/s0/mu0.40/v5-a0/granule/granule.xyzr"));
  std::string rebuild = args;
  rebuild.replace(rebuild.find(out.string()), out.string().size(), records.string());
  r = test::run_app("study", rebuild + " --report-only");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::read_all(records / "study.csv"), before);
  fs::remove_all(dir);
}

TEST(ImpactStudy, BadListsAreRefusedByNameBeforeAnyRun) {
  const fs::path dir = fs::path(::testing::TempDir()) / "agglo_impact_study_bad";
  fs::remove_all(dir);
  for (const char* set :
       {"study.impact_velocity=[1,-2]", "study.impact_velocity=[0]", "study.impact_angle=[90]",
        "study.impact_angle=[-5]", "study.impact_velocity=[2,2.0]"}) {
    const test::AppResult r = test::run_app("study", "--config " + std::string(AGGLO_SOURCE_DIR) +
                                                         "/data/presets/quick.toml --set " + set +
                                                         " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << set << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string(set).substr(0, std::string(set).find('='))),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir)) << set;
  }
}

}  // namespace
}  // namespace agglo::study
