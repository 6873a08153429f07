// agglo-compress as a user runs it: bad input refused with exit 2 and nothing written; SIGINT
// writes a checkpoint and exits 130; --resume continues to the same bits; a damaged checkpoint is
// refused and left as it was.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "agglo/io/xyzr.hpp"
#include "app_runner.hpp"
#include "files.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

using test::read_all;

// Starts `command` through the shell in the background, its output discarded; its pid (< 0 if
// fork failed).
pid_t start_quietly(const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command + " >/dev/null 2>&1").c_str(), nullptr);
    ::_exit(127);
  }
  return pid;
}

namespace fs = std::filesystem;

class CompressApp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "agglo_compress_app/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    granule_ = dir_ + "/granule.xyzr";
    io::write_xyzr(granule_, fcc_ball(15e-6, 5e-6, 0.001, 2600.0));
  }
  std::string common() const {
    return "--granule " + granule_ + " --config " + std::string(AGGLO_SOURCE_DIR) +
           "/data/presets/paper.toml --set compress.relax_time=2e-6 --set compress.strain_max=0.02"
           " --set compress.platen_speed=0.02 --set compress.output_every=200"
           " --set run.checkpoint_every=2000 --set compress.vtk_every=1000 --quiet";
  }
  std::string dir_, granule_;
};

TEST_F(CompressApp, BadInputExitsTwoAndWritesNothing) {
  const std::string out = dir_ + "/out";
  const std::string overlapping = dir_ + "/overlapping.xyzr";
  {
    std::ofstream f(overlapping);
    f << "# id x y z radius\n1 0 0 0 5e-6\n2 6e-6 0 0 5e-6\n";
  }
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--granule " + dir_ + "/missing.xyzr", "missing.xyzr"},
      {"--granule " + granule_ + " --set compress.strain_max=0", "compress.strain_max"},
      {"--granule " + granule_ + " --set compress.strain_max=-0.1", "compress.strain_max"},
      {"--granule " + granule_ + " --set compress.platen_speed=0", "compress.platen_speed"},
      {"--granule " + granule_ + " --set compress.platen_speed=-1", "compress.platen_speed"},
      {"", "--granule"},
      // Two particles inside one another (e.g. a file in the wrong units): named by file and line.
      {"--granule " + overlapping, "overlapping.xyzr:3"},
  };
  for (const Case& c : cases) {
    const test::AppResult r = test::run_app("compress", c.args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("agglo-compress: error:"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << "nothing written for: " << c.args;
  }
}

TEST_F(CompressApp, InterruptedRunResumesToTheSameBits) {
  const std::string whole = dir_ + "/whole", part = dir_ + "/part";
  ASSERT_EQ(test::run_app("compress", common() + " --out " + whole).exit_code, 0);

  const std::string command =
      std::string(AGGLO_APP_DIR) + "/agglo-compress " + common() + " --threads 2 --out " + part;
  const pid_t pid = start_quietly(command);
  ASSERT_GE(pid, 0);
  // Interrupt once the run is under way: a few series rows written.
  for (int tries = 0; tries < 6000; ++tries) {
    std::ifstream series(part + "/series.csv");
    int lines = 0;
    for (std::string l; std::getline(series, l);)
      ++lines;
    if (lines >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the run ended before the interrupt arrived";
  ASSERT_EQ(WEXITSTATUS(status), 130);
  ASSERT_TRUE(fs::exists(part + "/checkpoint/state.ckpt"));
  EXPECT_FALSE(fs::exists(part + "/summary.json")) << "an interrupted run has no summary yet";

  const test::AppResult resumed =
      test::run_app("compress", "--resume " + part + " --threads 1 --quiet");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(read_all(whole + "/series.csv"), read_all(part + "/series.csv"));
  EXPECT_EQ(read_all(whole + "/final.xyzr"), read_all(part + "/final.xyzr"));
  // The resumed run's frame collections are whole: the same frames at the same times, and the
  // last frame holds the same bytes.
  for (const char* pvd : {"particles.pvd", "contacts.pvd", "platens.pvd"})
    EXPECT_EQ(read_all(whole + "/vtk/" + pvd), read_all(part + "/vtk/" + pvd)) << pvd;
  const std::string last = read_all(whole + "/vtk/particles.pvd");
  const auto at = last.rfind("particles_");
  ASSERT_NE(at, std::string::npos);
  const std::string name = last.substr(at, std::string("particles_000000.vtp").size());
  EXPECT_EQ(read_all(whole + "/vtk/" + name), read_all(part + "/vtk/" + name)) << name;
}

TEST_F(CompressApp, ASecondWriterIsRefusedAndTheFirstEndsAsIfAlone) {
  const std::string alone = dir_ + "/alone", shared = dir_ + "/shared";
  ASSERT_EQ(test::run_app("compress", common() + " --out " + alone).exit_code, 0);

  const std::string command =
      std::string(AGGLO_APP_DIR) + "/agglo-compress " + common() + " --out " + shared;
  const pid_t pid = start_quietly(command);
  ASSERT_GE(pid, 0);
  // Once the first holds the folder, a second (another friction, another strain) is refused.
  for (int tries = 0; tries < 6000; ++tries) {
    if (read_all(shared + "/.agglo.lock").rfind("pid ", 0) == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const test::AppResult second = test::run_app(
      "compress",
      common() + " --set contact.friction=0.9 --set compress.strain_max=0.01 --out " + shared);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  if (second.output.find("in use") == std::string::npos && second.exit_code == 0)
    GTEST_SKIP() << "the first run ended before the second started";
  EXPECT_EQ(second.exit_code, 2) << second.output;
  for (const std::string& part :
       {shared, "pid " + std::to_string(pid), std::string("agglo-compress")})
    EXPECT_NE(second.output.find(part), std::string::npos) << part << "\n" << second.output;
  // The first's results are those of the same run alone.
  for (const char* file : {"series.csv", "final.xyzr", "vtk/particles.pvd"})
    EXPECT_EQ(read_all(alone + "/" + file), read_all(shared + "/" + file)) << file;
  // Finished, the folder is free again: a later run takes it without a note.
  const test::AppResult again = test::run_app("compress", common() + " --out " + shared);
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output.find("taking over"), std::string::npos) << again.output;
}

TEST_F(CompressApp, TheLockOfADeadRunIsTakenOverAndSaidSo) {
  const std::string out = dir_ + "/out";
  fs::create_directories(out);
  // As a SIGKILLed run leaves it: the record of a pid that no longer runs.
  {
    std::ofstream lock(out + "/.agglo.lock");
    lock << "pid 2147480000\ncommand agglo-compress --out " << out << "\n";
  }
  const std::string args = common();
  const test::AppResult r = test::run_app(
      "compress", args.substr(0, args.size() - std::string(" --quiet").size()) + " --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("taking over"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pid 2147480000"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no longer running"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
}

TEST_F(CompressApp, DamagedCheckpointIsRefusedAndKept) {
  const std::string out = dir_ + "/run";
  ASSERT_EQ(test::run_app("compress", common() + " --out " + out).exit_code, 0);
  const std::string ckpt = out + "/checkpoint/state.ckpt";
  std::string bytes = read_all(ckpt);
  bytes[bytes.size() / 2] ^= 0x10;
  std::ofstream(ckpt, std::ios::binary | std::ios::trunc) << bytes;
  const test::AppResult r = test::run_app("compress", "--resume " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("checksum"), std::string::npos) << r.output;
  EXPECT_EQ(read_all(ckpt), bytes) << "the refused checkpoint is left as it was";
}

TEST_F(CompressApp, FinishedRunWritesEverySummaryField) {
  const std::string out = dir_ + "/run";
  const test::AppResult r = test::run_app("compress", common() + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string summary = read_all(out + "/summary.json");
  for (const char* key :
       {"peak_stress", "peak_stress_ratio", "peak_strain", "sigma_c", "packing_fraction",
        "wet_coordination", "contact_coordination", "particles", "diameter", "liquid_volume",
        "liquid_audit_max_rel_error", "inertial_number", "steps", "wall_seconds",
        "particle_steps_per_second", "threads"})
    EXPECT_NE(summary.find(std::string("\"") + key + "\""), std::string::npos) << key;
  const std::string header = read_all(out + "/series.csv").substr(0, 400);
  for (const char* column :
       {"time", "strain", "gap", "stress_wall", "stress_internal", "stress_internal_sphere",
        "stress_ratio", "wet_coordination", "bonds", "kinetic_energy", "liquid_total"})
    EXPECT_NE(header.find(column), std::string::npos) << column;
  EXPECT_NE(read_all(out + "/run.json").find("config_toml"), std::string::npos);
}

}  // namespace
}  // namespace agglo
