// agglo-run as a user runs it: pack -> extract -> compress into one folder; run again, and every
// finished stage is reused (no stage app runs, the files keep their bits and times); change only
// the friction, and the packing and granule are reused while the compression is redone; change the
// seed, and everything is redone.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app_runner.hpp"
#include "files.hpp"

namespace agglo {
namespace {

using test::read_all;

namespace fs = std::filesystem;

// A point small enough for a test: 100 particles cut from 1000, a short strain.
const char* kSmallPoint = R"(
[granule]
particles = 100
[pack]
particles = 1000
[compress]
strain_max = 0.03
inertial_number = 1e-2
relax_time = 5e-6
output_every = 200
)";

class RunApp : public ::testing::Test {
 protected:
  void SetUp() override {
    // A folder per test: CTest runs the tests of this fixture at the same time.
    dir_ = fs::path(::testing::TempDir()) / "agglo_run_app" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "small.toml") << kSmallPoint;
  }
  std::string args(const std::string& extra = "") const {
    return "--config " + std::string(AGGLO_SOURCE_DIR) + "/data/presets/quick.toml --config " +
           (dir_ / "small.toml").string() + " --out " + (dir_ / "point").string() + " " + extra;
  }
  fs::path dir_;
};

TEST_F(RunApp, FinishedStagesAreReusedAndAChangedKeyRedoesOnlyWhatItFeeds) {
  const fs::path point = dir_ / "point";
  const test::AppResult first = test::run_app("run", args());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  for (const char* file :
       {"pack/packing.xyzr", "pack/pack.json", "granule/granule.xyzr", "granule/granule.json",
        "compress/summary.json", "compress/series.csv", "compress/run.json"})
    EXPECT_TRUE(fs::exists(point / file)) << file;
  // What a user reads at the end: the headline numbers and where the files are.
  EXPECT_NE(first.output.find("sigma_p/sigma_c ="), std::string::npos) << first.output;
  EXPECT_NE(first.output.find((point / "compress/summary.json").string()), std::string::npos);
  const nlohmann::json summary = nlohmann::json::parse(read_all(point / "compress/summary.json"));
  EXPECT_EQ(summary.at("particles").get<int>(), 100);

  const std::string packing = read_all(point / "pack/packing.xyzr");
  const std::string granule = read_all(point / "granule/granule.xyzr");
  const std::string series = read_all(point / "compress/series.csv");
  const auto packing_time = fs::last_write_time(point / "pack/packing.xyzr");
  const auto series_time = fs::last_write_time(point / "compress/series.csv");

  const test::AppResult again = test::run_app("run", args());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("reusing the packing"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("reusing the granule"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("already done"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("agglo-pack:"), std::string::npos) << "no stage app ran";
  EXPECT_EQ(fs::last_write_time(point / "pack/packing.xyzr"), packing_time);
  EXPECT_EQ(fs::last_write_time(point / "compress/series.csv"), series_time);

  // The friction feeds only the compression (packings are made with pack.friction).
  const test::AppResult friction = test::run_app("run", args("--set contact.friction=0.2"));
  ASSERT_EQ(friction.exit_code, 0) << friction.output;
  EXPECT_NE(friction.output.find("reusing the packing"), std::string::npos) << friction.output;
  EXPECT_NE(friction.output.find("reusing the granule"), std::string::npos) << friction.output;
  EXPECT_EQ(read_all(point / "pack/packing.xyzr"), packing);
  EXPECT_EQ(read_all(point / "granule/granule.xyzr"), granule);
  EXPECT_NE(read_all(point / "compress/series.csv"), series) << "the compression was redone";

  // The damping law's zeta feeds the packing's dashpots: it is packed again.
  const test::AppResult zeta = test::run_app("run", args("--set contact.damping_ratio=0.5"));
  ASSERT_EQ(zeta.exit_code, 0) << zeta.output;
  EXPECT_EQ(zeta.output.find("reusing the packing"), std::string::npos) << zeta.output;

  // The seed feeds the packing, so everything after it is redone.
  const test::AppResult seed = test::run_app("run", args("--seed 5"));
  ASSERT_EQ(seed.exit_code, 0) << seed.output;
  EXPECT_EQ(seed.output.find("reusing the packing"), std::string::npos) << seed.output;
  EXPECT_NE(read_all(point / "pack/packing.xyzr"), packing);
  EXPECT_NE(read_all(point / "granule/granule.xyzr"), granule);
}

// The stages an earlier build finished are reused by this one: tests/fixtures/stages-4342858 is a
// run of the build of 4342858 (2026-12-23; its demo.toml and tiny.toml beside it), its stages'
// inputs.toml as that build wrote them. A default that changes, or a key written anew into every
// configuration, would make this build redo them all; a key added at its default must not.
TEST_F(RunApp, StagesFinishedByAnEarlierBuildAreReused) {
  const fs::path fixture = fs::path(AGGLO_SOURCE_DIR) / "tests/fixtures/stages-4342858";
  const fs::path point = dir_ / "earlier";
  fs::copy(fixture / "run", point, fs::copy_options::recursive);
  const test::AppResult r = test::run_app(
      "run", "--config " + (fixture / "demo.toml").string() + " --config " +
                 (fixture / "tiny.toml").string() + " --out " + point.string() + " --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reusing the packing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("reusing the granule"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is already done"), std::string::npos) << r.output;
  EXPECT_EQ(test::read_all(point / "compress/summary.json"),
            test::read_all(fixture / "run/compress/summary.json"));
}

TEST_F(RunApp, BadConfigurationExitsTwoAndRunsNoStage) {
  const test::AppResult r = test::run_app("run", args("--set granule.particles=0"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("granule.particles"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "point" / "pack")) << r.output;
}

}  // namespace
}  // namespace agglo
