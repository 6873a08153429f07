// Every input of the fuzz corpora — the seeds in tests/fuzz/<target>/ and each input that once
// crashed a reader, kept in tests/fuzz/regressions/<target>/ — fed to the same entry points the
// libFuzzer targets drive. Each must end in acceptance or a clean InputError: no other exception,
// no broken round trip, and (under the asan preset) no sanitizer report.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "fuzz_targets.hpp"

namespace agglo {
namespace fuzz {
// Test names and messages show the target's name, not the bytes of its pointers.
void PrintTo(const Target& target, std::ostream* out) {
  *out << target.name;
}
}  // namespace fuzz
namespace {

namespace fs = std::filesystem;

void replay(const fuzz::Target& target, const std::string& folder, int& count) {
  if (!fs::is_directory(folder)) return;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string data = bytes.str();
    try {
      target.run(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << target.name << ": " << entry.path().string() << ": " << e.what();
    }
    ++count;
  }
}

class FuzzCorpus : public ::testing::TestWithParam<fuzz::Target> {};

TEST_P(FuzzCorpus, EveryInputEndsInAcceptanceOrACleanError) {
  const std::string root = std::string(AGGLO_SOURCE_DIR) + "/tests/fuzz/";
  int seeds = 0, regressions = 0;
  replay(GetParam(), root + GetParam().name, seeds);
  replay(GetParam(), root + "regressions/" + GetParam().name, regressions);
  EXPECT_GT(seeds, 0) << "no seed corpus in " << root << GetParam().name;
  std::cout << GetParam().name << ": " << seeds << " seeds, " << regressions
            << " regression inputs replayed\n";
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzCorpus, ::testing::ValuesIn(fuzz::targets()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace agglo
