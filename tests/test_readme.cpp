// The README shows what the demo prints: its example output is checked against a real run of
// data/presets/demo.toml, so a change of the physics that moves the demo's numbers cannot leave
// the README behind (results are the same bits for any thread count, so the numbers are exact).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

}  // namespace
}  // namespace agglo
