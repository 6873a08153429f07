// What a run leaves when it does not end well. Killed with SIGKILL at seeded random moments —
// some while a checkpoint, a frame or the series is being written — agglo-compress resumes from its
// last complete checkpoint to the bits of an uninterrupted run, and no file under its final name is
// ever half-written. On a full disk it stops with exit 1 and a message naming the file, and what it
// wrote before is intact. A diverging run stops at once, writes its diagnostic frame and leaves the
// last good checkpoint as it was.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "agglo/experiments/compression.hpp"
#include "agglo/experiments/lattice.hpp"
#include "agglo/io/binary.hpp"
#include "agglo/io/checkpoint.hpp"
#include "agglo/io/pvd.hpp"
#include "agglo/io/xyzr.hpp"
#include "app_runner.hpp"
#include "files.hpp"

namespace agglo {
namespace {

using test::read_all;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool small_scale() {
  const char* scale = std::getenv("AGGLO_TEST_SCALE");
  return scale != nullptr && std::string(scale) == "small";
}

// A child process running `command` through the shell, its output into `log`.
pid_t spawn(const std::string& command, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", ("exec " + command + " >" + log + " 2>&1").c_str(), nullptr);
    ::_exit(127);
  }
  return pid;
}

// Waits for the child for at most `timeout`; true (and its status) once it has ended.
bool wait_for(pid_t pid, Clock::duration timeout, int& status) {
  const auto until = Clock::now() + timeout;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return true;
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

bool is_temporary(const fs::path& p) {
  return p.filename().string().find(".tmp.") != std::string::npos;
}

// Every file under its final name in a run's folder is whole: the checkpoint loads, every text
// file ends with its last line, JSON parses, the collections parse and name existing frames, every
// frame ends with its closing tag. Returns what is wrong, or "" when nothing is.
std::string incomplete_file(const std::string& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file() || is_temporary(entry.path())) continue;
    const std::string path = entry.path().string();
    const std::string ext = entry.path().extension().string();
    const std::string bytes = read_all(path);
    try {
      if (ext == ".ckpt") {
        (void)CompressionTest::load(io::read_checkpoint(path, "agglo-compress"), path);
      } else if (ext == ".json") {
        if (!nlohmann::json::accept(bytes)) return path + ": not whole JSON";
      } else if (ext == ".xyzr") {
        (void)io::read_xyzr(path, 2600.0, std::numeric_limits<double>::infinity());
        if (bytes.empty() || bytes.back() != '\n') return path + ": last line cut";
      } else if (ext == ".csv") {
        std::istringstream lines(bytes);
        std::string header, line;
        std::getline(lines, header);
        const auto columns = std::count(header.begin(), header.end(), ',');
        while (std::getline(lines, line))
          if (std::count(line.begin(), line.end(), ',') != columns)
            return path + ": a row with a column missing";
        if (bytes.empty() || bytes.back() != '\n') return path + ": last row cut";
      } else if (ext == ".pvd") {
        for (const io::PvdEntry& e : io::read_pvd(path))
          if (!fs::exists(entry.path().parent_path() / e.file))
            return path + ": names a missing frame " + e.file;
      } else if (ext == ".vtp") {
        if (bytes.find("</VTKFile>") == std::string::npos) return path + ": frame cut short";
      }
    } catch (const std::exception& e) {
      return path + ": " + e.what();
    }
  }
  return "";
}

class CrashSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "agglo_crash_safety/" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    granule_ = dir_ + "/granule.xyzr";
    // About a hundred spheres of 10 µm in an fcc ball.
    io::write_xyzr(granule_, fcc_ball(26e-6, 5e-6, 0.001, 2600.0));
  }
  // A short compression with a checkpoint every 600 steps, a series row every 100 and a frame
  // every 300, so that the run spends a good part of its time writing.
  std::string args(double strain) const {
    return "--granule " + granule_ + " --config " + std::string(AGGLO_SOURCE_DIR) +
           "/data/presets/paper.toml --set compress.relax_time=1e-6 --set compress.strain_max=" +
           std::to_string(strain) +
           " --set compress.platen_speed=0.05 --set compress.output_every=100"
           " --set run.checkpoint_every=600 --set compress.vtk_every=300 --threads 1 --quiet";
  }
  std::string command(const std::string& a) const {
    return std::string(AGGLO_APP_DIR) + "/agglo-compress " + a;
  }
  std::string dir_, granule_;
};

// When a kill lands: at a moment drawn at random, or while a file of one kind is being written.
enum class Moment { any, checkpoint, frame, series };

class Watch {
 public:
  // Watches the folders a run writes into for a temporary file of the given kind being written.
  Watch(const std::string& out, Moment moment) : moment_(moment) {
    fd_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    for (const std::string& d : {out, out + "/checkpoint", out + "/vtk"})
      ::inotify_add_watch(fd_, d.c_str(), IN_MODIFY);
  }
  ~Watch() { ::close(fd_); }
  // True once a matching temporary file has had data written to it; waits at most a millisecond.
  bool writing() {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 1) <= 0) return false;
    alignas(inotify_event) char buffer[4096];
    const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
    for (ssize_t at = 0; at < n;) {
      const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
      at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
      if (e->len == 0) continue;
      const std::string name = e->name;
      if (name.find(".tmp.") == std::string::npos) continue;
      if ((moment_ == Moment::checkpoint && name.find(".ckpt") != std::string::npos) ||
          (moment_ == Moment::frame && name.find(".vtp") != std::string::npos) ||
          (moment_ == Moment::series && name.find("series.csv") != std::string::npos))
        return true;
    }
    return false;
  }

 private:
  int fd_ = -1;
  Moment moment_;
};

TEST_F(CrashSafety, KilledAtRandomMomentsAlwaysResumesToTheSameBits) {
  const double strain = small_scale() ? 0.01 : 0.02;
  const std::string whole = dir_ + "/whole";
  const auto start = Clock::now();
  const test::AppResult reference = test::run_app("compress", args(strain) + " --out " + whole);
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const auto run_time = Clock::now() - start;
  std::cout << "uninterrupted run: " << std::chrono::duration<double>(run_time).count() << " s\n";

  std::mt19937_64 rng(20261213);
  constexpr int kKills = 20;
  int kills = 0, chains = 0, torn = 0, resumes = 0;
  while (kills < kKills) {
    const std::string out = dir_ + "/killed" + std::to_string(chains++);
    fs::create_directories(out + "/checkpoint");
    fs::create_directories(out + "/vtk");
    const std::string log = dir_ + "/log" + std::to_string(chains);
    bool finished = false;
    for (int attempt = 0; !finished; ++attempt) {
      ASSERT_LT(attempt, 200) << "the run makes no progress between kills";
      const bool resumable = fs::exists(out + "/checkpoint/state.ckpt");
      resumes += resumable ? 1 : 0;
      const std::string cmd = resumable ? command("--resume " + out + " --threads 1 --quiet")
                                        : command(args(strain) + " --out " + out);
      if (kills == kKills) {
        const test::AppResult last =
            test::run_app("compress", resumable ? "--resume " + out + " --threads 1 --quiet"
                                                : args(strain) + " --out " + out);
        ASSERT_EQ(last.exit_code, 0) << last.output;
        finished = true;
        break;
      }
      // Half the kills at a moment drawn uniformly over the first quarter of the run's time after
      // its start, the others at one of the first six writes into a temporary checkpoint, frame or
      // series file.
      const Moment moment = kills % 2 == 0 ? Moment::any : Moment(1 + (kills / 2) % 3);
      std::uniform_real_distribution<double> fraction(0.0, 0.25);
      const auto delay = std::chrono::duration_cast<Clock::duration>(run_time * fraction(rng));
      int writes_to_skip = std::uniform_int_distribution<int>(0, 5)(rng);
      Watch watch(out, moment);
      const pid_t pid = spawn(cmd, log);
      ASSERT_GT(pid, 0);
      int status = 0;
      bool ended = false;
      const auto began = Clock::now();
      for (;;) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
          ended = true;
          break;
        }
        if (moment == Moment::any ? Clock::now() - began >= delay
                                  : watch.writing() && writes_to_skip-- == 0)
          break;
        if (Clock::now() - began > 4 * run_time + std::chrono::seconds(30)) break;
        if (moment == Moment::any) std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      if (!ended) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        ++kills;
        // The killed process's own temporary files (named after its pid): it died writing them.
        const std::string mine = ".tmp." + std::to_string(pid);
        for (const auto& entry : fs::recursive_directory_iterator(out))
          if (entry.path().filename().string().find(mine) != std::string::npos) ++torn;
      }
      ASSERT_EQ(incomplete_file(out), "") << "after kill " << kills;
      if (ended) {
        ASSERT_TRUE(WIFEXITED(status)) << read_all(log);
        ASSERT_EQ(WEXITSTATUS(status), 0) << read_all(log);
        finished = true;
      }
    }
    // The resumed run cleared the temporaries its killed predecessors left.
    for (const auto& entry : fs::recursive_directory_iterator(out))
      EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos)
          << entry.path() << " left behind";
    EXPECT_EQ(read_all(whole + "/final.xyzr"), read_all(out + "/final.xyzr")) << out;
    EXPECT_EQ(read_all(whole + "/series.csv"), read_all(out + "/series.csv")) << out;
    for (const char* pvd : {"particles.pvd", "contacts.pvd", "platens.pvd"})
      EXPECT_EQ(read_all(whole + "/vtk/" + pvd), read_all(out + "/vtk/" + pvd)) << out << pvd;
  }
  std::cout << kills << " kills over " << chains << " runs, " << resumes
            << " resumed from a checkpoint; " << torn
            << " temporary files left by a kill while writing them\n";
  EXPECT_GT(torn, 0) << "no kill landed while a file was being written";
  EXPECT_GT(resumes, kKills / 2) << "most kills should find a checkpoint to resume from";
}

// Where particle 0's x velocity sits in a compression checkpoint's payload: after the protocol
// tag, the configuration and stability record, the state tag, the three position arrays and the
// velocity array's length (io/binary.hpp writes each string and array with its length first).
std::size_t velocity_offset(const std::string& payload, std::size_t particles) {
  io::BinaryReader r(payload, "payload");
  (void)r.get<std::uint32_t>();
  const std::string config = r.get_string();
  const std::string limits = r.get_string();
  return 4 + (8 + config.size()) + (8 + limits.size()) + 4 + 3 * (8 + 8 * particles) + 8;
}

TEST_F(CrashSafety, ADivergingRunStopsWithAFrameAndKeepsItsCheckpoint) {
  const Config config = load_config(
      {std::string(AGGLO_SOURCE_DIR) + "/data/presets/paper.toml"},
      {"compress.relax_time=1e-6", "compress.strain_max=0.002", "compress.vtk_every=300"});
  const CompressionTest test(config, io::read_xyzr(granule_, config.particles.density));
  std::string payload = test.save();
  const std::size_t n = test.simulation().particles().size();
  const std::int64_t id = test.simulation().particles().id[0];
  // The first particle at 10 km/s: 10 µm in a step of at most 1 ns, ten times the skin.
  double v = 0;
  std::memcpy(&v, payload.data() + velocity_offset(payload, n), sizeof(v));
  ASSERT_EQ(v, 0.0) << "the payload's layout changed: update velocity_offset";
  const double fast = 1e4;
  std::memcpy(payload.data() + velocity_offset(payload, n), &fast, sizeof(fast));
  ASSERT_EQ(CompressionTest::load(payload, "edited")->simulation().particles().vx[0], fast);

  const std::string out = dir_ + "/run";
  const std::string ckpt = out + "/checkpoint/state.ckpt";
  io::write_checkpoint(ckpt, "agglo-compress", payload);
  const std::string before = read_all(ckpt);
  const test::AppResult r = test::run_app("compress", "--resume " + out + " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("agglo-compress: error: the run diverged at step 1: particle " +
                          std::to_string(id) + " "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("Likely cause: the time step is too large"), std::string::npos)
      << r.output;
  // The diagnostic frame: the diverged state, beside the results, with the far-flung particle.
  const ParticleStore diverged =
      io::read_xyzr(out + "/diverged.xyzr", 2600.0, std::numeric_limits<double>::infinity());
  ASSERT_EQ(diverged.size(), n);
  EXPECT_GT(diverged.x[0], test.simulation().particles().x[0] + 5e-6);
  EXPECT_TRUE(fs::exists(out + "/vtk/particles.pvd"));
  EXPECT_EQ(read_all(ckpt), before) << "the last good checkpoint is left as it was";
  EXPECT_FALSE(fs::exists(out + "/final.xyzr"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  EXPECT_EQ(incomplete_file(out), "");
}

// A small tmpfs of its own, where the machine lets the test mount one (root, or a container that
// allows it); unmounted at the end.
class FullDisk : public CrashSafety {
 protected:
  void SetUp() override {
    CrashSafety::SetUp();
    disk_ = dir_ + "/disk";
    fs::create_directories(disk_);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=4m") != 0) {
      const int err = errno;
      GTEST_SKIP() << "cannot mount a tmpfs at " << disk_ << " (" << std::strerror(err)
                   << "): the full-disk test needs root or CAP_SYS_ADMIN";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
  }
  std::string disk_;
  bool mounted_ = false;
};

// Fills the file system holding `path` to the last byte.
void fill(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::setvbuf(f, nullptr, _IONBF, 0);
  const std::vector<char> block(1 << 16, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
  }
  while (std::fwrite(block.data(), 1, 1, f) == 1) {
  }
  std::fclose(f);
}

TEST_F(FullDisk, TheRunStopsNamingTheFileAndKeepsWhatItWrote) {
  const std::string out = disk_ + "/run", log = dir_ + "/log";
  const pid_t pid = spawn(command(args(0.02) + " --out " + out), log);
  ASSERT_GT(pid, 0);
  // A run stopped and never let go would outlive a failed assertion: end it on the way out.
  bool reaped = false;
  const std::unique_ptr<void, std::function<void(void*)>> reaper(this, [&](void*) {
    if (!reaped) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  });
  // Once the first checkpoint is there, stop the run, fill the disk and let it go on.
  const auto began = Clock::now();
  while (!fs::exists(out + "/checkpoint/state.ckpt") &&
         Clock::now() - began < std::chrono::minutes(5))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  std::map<std::string, std::string> before;
  for (const auto& entry : fs::recursive_directory_iterator(out))
    if (entry.is_regular_file() && !is_temporary(entry.path()))
      before[entry.path().string()] = read_all(entry.path().string());
  fill(disk_ + "/filler");
  ASSERT_EQ(::kill(pid, SIGCONT), 0);
  int status = 0;
  ASSERT_TRUE(wait_for(pid, std::chrono::minutes(5), status)) << "the run did not stop";
  reaped = true;
  const std::string output = read_all(log);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status) << ": " << output;
  EXPECT_EQ(WEXITSTATUS(status), 1) << output;
  EXPECT_NE(output.find("agglo-compress: error: "), std::string::npos) << output;
  EXPECT_NE(output.find("No space left on device"), std::string::npos) << output;
  EXPECT_NE(output.find(out + "/"), std::string::npos) << "the message names the file: " << output;
  fs::remove(disk_ + "/filler");
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  for (const auto& [path, bytes] : before)
    EXPECT_TRUE(fs::exists(path)) << path << " was there before the disk filled up";
  for (const auto& entry : fs::recursive_directory_iterator(out))
    EXPECT_FALSE(is_temporary(entry.path())) << entry.path() << " left behind";
  // Every file is whole, the checkpoint among them: it loads, so the run resumes once there is
  // room again.
  EXPECT_EQ(incomplete_file(out), "");
}

}  // namespace
}  // namespace agglo
