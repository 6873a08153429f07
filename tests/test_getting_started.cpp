// docs/getting-started.md stays true: every command in its ```sh blocks names a script or an app
// that exists, every option it gives is one that app's --help lists, every configuration file
// and `--set` it gives loads (a typo in a key is an error), and the study estimates it shows run.
// The demo it starts with runs in Readme.ItsExampleOutputIsWhatTheDemoPrints; the install and
// the example in CI's scripts/example; ParaView's commands need ParaView (scripts/paraview-check).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "agglo/setup/config.hpp"
#include "app_runner.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = AGGLO_SOURCE_DIR;

struct Guide {
  std::vector<std::string> commands;  // continuation lines joined
  std::string mine_toml;              // the block that starts "# mine.toml"
};

Guide read_guide() {
  std::ifstream in(kSource / "docs" / "getting-started.md");
  EXPECT_TRUE(in) << "docs/getting-started.md";
  Guide guide;
  std::string line, fence, block, pending;
  for (; std::getline(in, line);) {
    if (line.rfind("```", 0) == 0) {
      if (fence.empty()) {
        fence = line.substr(3);
        block.clear();
      } else {
        if (fence == "toml" && block.rfind("# mine.toml", 0) == 0) guide.mine_toml = block;
        fence.clear();
      }
      continue;
    }
    if (fence.empty()) continue;
    block += line + "\n";
    if (fence != "sh") continue;
    if (const auto hash = line.find("  #"); hash != std::string::npos) line.erase(hash);
    while (!line.empty() && line.back() == ' ')
      line.pop_back();
    if (!line.empty() && line.back() == '\\') {
      pending += line.substr(0, line.size() - 1);
      continue;
    }
    pending += line;
    if (pending.find_first_not_of(' ') != std::string::npos) guide.commands.push_back(pending);
    pending.clear();
  }
  return guide;
}

// Words as the shell splits them, quotes removed (the guide uses no variables inside quotes but
// "$HOME/agglo", kept as it is).
std::vector<std::string> words(const std::string& command) {
  std::vector<std::string> out;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (const char c : command) {
    if (quote) {
      if (c == quote)
        quote = 0;
      else
        word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == ' ') {
      if (in_word) out.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) out.push_back(word);
  return out;
}

TEST(GettingStarted, EveryCommandNamesWhatExistsAndItsConfigurationLoads) {
  const Guide guide = read_guide();
  ASSERT_FALSE(guide.mine_toml.empty()) << "the guide's mine.toml block";
  const fs::path dir = fs::path(::testing::TempDir()) / "getting-started";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "mine.toml") << guide.mine_toml;

  const std::string app_prefix = "build/release/apps/agglo-";
  int apps = 0, scripts = 0, estimates = 0;
  for (const std::string& command : guide.commands) {
    SCOPED_TRACE(command);
    const std::vector<std::string> w = words(command);
    ASSERT_FALSE(w.empty());
    if (w[0].rfind("scripts/", 0) == 0) {
      const fs::path script = kSource / w[0];
      EXPECT_TRUE(fs::exists(script)) << script;
      EXPECT_NE(fs::status(script).permissions() & fs::perms::owner_exec, fs::perms::none);
      ++scripts;
      continue;
    }
    if (w[0].rfind(app_prefix, 0) != 0) continue;  // cmake, paraview, pvpython
    const std::string app = w[0].substr(app_prefix.size());
    ASSERT_TRUE(fs::exists(fs::path(AGGLO_APP_DIR) / ("agglo-" + app))) << "agglo-" << app;
    const test::AppResult help = test::run_app(app, "--help");
    ASSERT_EQ(help.exit_code, 0) << help.output;
    std::vector<std::string> files, overrides;
    std::string args;
    for (std::size_t k = 1; k < w.size(); ++k) {
      std::string word = w[k];
      if (word.rfind("--", 0) == 0)
        EXPECT_NE(help.output.find(word), std::string::npos)
            << word << " is not an option of agglo-" << app;
      if (k > 1 && w[k - 1] == "--config") {
        word = word == "mine.toml" ? (dir / "mine.toml").string() : (kSource / word).string();
        files.push_back(word);
      }
      if (k > 1 && w[k - 1] == "--set") overrides.push_back(word);
      if (k > 1 && w[k - 1] == "--out") word = (dir / word).string();
      args += " '" + word + "'";
    }
    EXPECT_NO_THROW(load_config(files, overrides));
    // An estimate times a short run of the engine and runs nothing: cheap enough to run.
    if (command.find("--estimate") != std::string::npos) {
      const test::AppResult r = test::run_app(app, args);
      EXPECT_EQ(r.exit_code, 0) << r.output;
      EXPECT_NE(r.output.find("of wall time with"), std::string::npos) << r.output;
      ++estimates;
    }
    ++apps;
  }
  // The guide's walk: the stages one by one, resume, a study, render.
  EXPECT_GE(apps, 8);
  EXPECT_GE(scripts, 4);
  EXPECT_GE(estimates, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace agglo
