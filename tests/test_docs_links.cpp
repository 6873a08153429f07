// Docs that stay true: every relative link of every Markdown file in the repository names a file
// or folder that is there (anchors are not checked; web addresses are not followed).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

bool skipped_folder(const fs::path& p) {
  const std::string name = p.filename().string();
  return name == ".git" || name == "build" || name == "out" || name == "runs";
}

TEST(Docs, EveryRelativeLinkResolves) {
  const fs::path root = AGGLO_SOURCE_DIR;
  std::vector<std::string> broken;
  std::size_t links = 0;
  const std::regex link(R"(\]\(([^)\s]+)\))");
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    if (it->is_directory() && skipped_folder(it->path())) {
      it.disable_recursion_pending();
      continue;
    }
    if (it->path().extension() != ".md") continue;
    std::ifstream in(it->path());
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    for (auto m = std::sregex_iterator(s.begin(), s.end(), link); m != std::sregex_iterator();
         ++m) {
      std::string target = (*m)[1].str();
      if (target.rfind("http://", 0) == 0 || target.rfind("https://", 0) == 0 ||
          target.rfind("mailto:", 0) == 0 || target[0] == '#')
        continue;
      target = target.substr(0, target.find('#'));
      ++links;
      if (!fs::exists(it->path().parent_path() / target))
        broken.push_back(fs::relative(it->path(), root).string() + ": " + (*m)[1].str());
    }
  }
  EXPECT_GT(links, 20u) << "the scan found almost no links";
  std::string list;
  for (const std::string& b : broken)
    list += "\n  " + b;
  EXPECT_TRUE(broken.empty()) << broken.size() << " broken relative links:" << list;
}

}  // namespace
