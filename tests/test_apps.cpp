// What every app promises (docs/apps.md, "Every app"): --help lists the common options and exits 0;
// a bad configuration key, a wrong type, a negative stiffness or a negative friction is refused
// with exit code 2 and a message that names the key.
#include <gtest/gtest.h>

#include <filesystem>

#include "app_runner.hpp"

namespace agglo {
namespace {

std::vector<std::string> apps_with_config() {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(AGGLO_APP_DIR)) {
    const std::string file = e.path().filename().string();
    // agglo-render takes no configuration.
    if (file.rfind("agglo-", 0) == 0 && e.is_regular_file() && file != "agglo-render")
      names.push_back(file.substr(6));
  }
  std::sort(names.begin(), names.end());
  return names;
}

// agglo-bonds reads a frame, not a run: it has no --threads or --seed, and takes the frame first
// (its configuration is read, and refused, before the frame).
bool runs_a_simulation(const std::string& name) {
  return name != "bonds";
}
std::string frame_argument(const std::string& name) {
  return runs_a_simulation(name) ? "" : "no_such_frame ";
}

TEST(Apps, HelpListsTheCommonOptions) {
  const std::vector<std::string> names = apps_with_config();
  ASSERT_FALSE(names.empty());
  for (const std::string& name : names) {
    const test::AppResult r = test::run_app(name, "--help");
    EXPECT_EQ(r.exit_code, 0) << name;
    for (const char* option : {"--config", "--set", "--out", "--threads", "--seed", "--quiet"}) {
      const std::string o = option;
      if (!runs_a_simulation(name) && (o == "--threads" || o == "--seed")) continue;
      EXPECT_NE(r.output.find(option), std::string::npos) << name << " lacks " << option;
    }
  }
}

TEST(Apps, BadConfigurationExitsTwoNamingTheKey) {
  struct Case {
    std::string set, key;
  } cases[] = {{"contact.k_nn=3", "contact.k_nn"},
               {"contact.k_n=\\\"stiff\\\"", "contact.k_n"},
               {"contact.k_n=-5", "contact.k_n"},
               {"contact.friction=-0.1", "contact.friction"},
               {"nosuch.key=1", "nosuch"}};
  for (const std::string& name : apps_with_config()) {
    for (const Case& c : cases) {
      const test::AppResult r =
          test::run_app(name, frame_argument(name) + "--set \"" + c.set + "\" --out " +
                                  ::testing::TempDir() + "agglo_bad_cfg");
      EXPECT_EQ(r.exit_code, 2) << name << " " << c.set << "\n" << r.output;
      EXPECT_NE(r.output.find(c.key), std::string::npos) << name << ": " << r.output;
      EXPECT_NE(r.output.find("agglo-" + name + ": error:"), std::string::npos) << r.output;
    }
  }
}

TEST(Apps, ARunTooLargeForTheMachineIsRefusedBeforeItStarts) {
  // A billion particles: known to need about 2 TB before any allocation.
  const std::string out = ::testing::TempDir() + "agglo_too_large";
  std::filesystem::remove_all(out);
  for (const std::string name : {"pack", "run", "study"}) {
    const test::AppResult r =
        test::run_app(name,
                      "--set pack.particles=1000000000 --set granule.particles=1000 --set "
                      "study.friction=0.4 --set study.size_ratio=1 --out " +
                          out);
    EXPECT_EQ(r.exit_code, 2) << name << "\n" << r.output;
    for (const char* part : {"pack.particles = 1000000000", "TB of memory", "available"})
      EXPECT_NE(r.output.find(part), std::string::npos) << name << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << name << " wrote its folder";
  }
}

TEST(Apps, MissingConfigFileIsNamed) {
  for (const std::string& name : apps_with_config()) {
    const test::AppResult r =
        test::run_app(name, frame_argument(name) + "--config /nonexistent/agglo.toml");
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_NE(r.output.find("/nonexistent/agglo.toml"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace agglo
