// The README shows what the demo prints: its example output is checked against a real run of
// data/presets/demo.toml, so a change of the physics that moves the demo's numbers cannot leave
// the README behind (results are the same bits for any thread count, so the numbers are exact).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

#include "app_runner.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

// The line of `text` that begins (after spaces) with `start`, without its leading spaces.
std::string line_starting(const std::string& text, const std::string& start) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, start.size(), start) == 0)
      return line.substr(first);
  }
  return {};
}

TEST(Readme, ItsExampleOutputIsWhatTheDemoPrints) {
  std::ifstream in(std::string(AGGLO_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md";
  std::stringstream readme;
  readme << in.rdbuf();

  const fs::path out = fs::path(::testing::TempDir()) / "readme-demo";
  fs::remove_all(out);
  const test::AppResult r =
      test::run_app("run", "--config " + std::string(AGGLO_SOURCE_DIR) +
                               "/data/presets/demo.toml --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* start : {"peak stress", "granule "}) {
    const std::string shown = line_starting(readme.str(), start);
    ASSERT_FALSE(shown.empty()) << "README.md has no line starting with '" << start << "'";
    EXPECT_EQ(line_starting(r.output, start), shown)
        << "README.md's example output differs from the demo's; update the README";
  }
  fs::remove_all(out);
}

// The README's figure is drawn from the committed records: its data file is what
// scripts/readme-figure computes from them (the .png is drawn from the .dat, so the .dat is what
// is compared), so a point added to the records without the figure redrawn, or a figure edited
// by hand, fails here. The second half proves on a copy that the check passes on a true .dat and
// says "not what the records give" (exit 3) on a changed one.
TEST(Readme, ItsFigureIsWhatTheCommittedRecordsGive) {
  const auto check = [](const fs::path& top) {
    const int status =
        std::system(("bash '" + (top / "scripts/readme-figure").string() + "' --check").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const fs::path source(AGGLO_SOURCE_DIR);
  EXPECT_EQ(check(source), 0)
      << "docs/images/paper_scale_strength_vs_friction.dat is not what the records give: run "
         "scripts/readme-figure";

  // A copy of the script and its inputs: the check passes on it, then fails with one number of
  // the .dat changed.
  const fs::path copy = fs::path(::testing::TempDir()) / "readme-figure";
  fs::remove_all(copy);
  for (const char* file : {"scripts/readme-figure", "docs/reproduction/paper-grid/study.json",
                           "docs/reproduction/paper-grid-2026-12-22/study.csv",
                           "docs/images/paper_scale_strength_vs_friction.dat"}) {
    fs::create_directories((copy / file).parent_path());
    fs::copy_file(source / file, copy / file);
  }
  EXPECT_EQ(check(copy), 0) << "the copy lacks a file the script reads";
  const fs::path dat = copy / "docs/images/paper_scale_strength_vs_friction.dat";
  std::stringstream text;
  text << std::ifstream(dat).rdbuf();
  std::string changed = text.str();
  const auto at = changed.find("\n0.2 ");
  ASSERT_NE(at, std::string::npos) << "no point at mu = 0.2 in " << dat;
  changed.replace(at, 5, "\n0.2 9");  // 0.768167 becomes 90.768167
  std::ofstream(dat) << changed;
  EXPECT_EQ(check(copy), 3) << "--check passed a .dat that the records do not give";
  fs::remove_all(copy);
}

}  // namespace
}  // namespace agglo
