// agglo-study through a real Slurm (scripts/slurm-local: Debian's slurmctld, slurmd and munge on
// this machine). The tiny study of test_study.cpp submitted as job arrays completes, and its
// study.csv and figures equal those of the same study run by the local scheduler (same seeds,
// same bits; only the columns that time the machine differ). A point made to fail (a damaged
// granule) is reported with its exit code by the aggregation job, --resume resubmits it alone,
// and once repaired the table is again the local one. Bad [slurm] keys are refused, naming the key.
//
// The test starts and stops its own cluster, in a folder of its own on free ports, so it neither
// meets a user's cluster nor a concurrent test run. Every wait is bounded; the daemons are
// stopped by a destructor (so on a failed assertion too) and, should this process be killed,
// by the watchdog slurm-local runs for it (SLURM_LOCAL_OWNER). Skipped, saying why, only where
// Slurm's packages are not installed.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "app_runner.hpp"
#include "files.hpp"
#include "tiny_study.hpp"

namespace agglo {
namespace {

using test::read_all;
using test::write_all;

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

json read_json(const fs::path& path) {
  return json::parse(read_all(path), nullptr, false);
}

struct Shell {
  int exit_code = -1;
  std::string output;
};

Shell shell(const std::string& command) {
  Shell r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0)
    r.output.append(buffer, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

bool on_path(const char* program) {
  return shell(std::string("command -v ") + program + " >/dev/null").exit_code == 0;
}

// The Slurm and munge programs slurm-local needs (Debian 12: slurmctld, slurmd, slurm-client,
// munge); slurmctld, slurmd and munged are in /usr/sbin, which a user's PATH may lack.
std::string missing_slurm_programs() {
  std::string missing;
  for (const char* p : {"slurmctld", "slurmd", "munged", "mungekey", "sbatch", "squeue", "scontrol",
                        "scancel", "sinfo"})
    if (!on_path(p) && !fs::exists(fs::path("/usr/sbin") / p)) missing += std::string(" ") + p;
  return missing;
}

// A cluster of the test's own, stopped by the destructor whatever happened in between.
class LocalSlurm {
 public:
  explicit LocalSlurm(fs::path base) : base_(std::move(base)) {}
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;

  Shell start() {
    fs::remove_all(base_);
    started_ = true;
    return shell(
        fmt::format("PATH=\"$PATH:/usr/sbin\" SLURM_LOCAL_OWNER={} SLURM_LOCAL_TIMEOUT=60 "
                    "{}/scripts/slurm-local start {}",
                    ::getpid(), AGGLO_SOURCE_DIR, base_.string()));
  }

  // Pids of the daemons (and watchdog) this cluster recorded.
  std::vector<pid_t> pids() const {
    std::vector<pid_t> p;
    for (const char* f : {"munged.pid", "slurmctld.pid", "slurmd.pid", "watchdog.pid"}) {
      std::ifstream in(base_ / "run" / f);
      long pid = 0;
      if (in >> pid && pid > 0) p.push_back(static_cast<pid_t>(pid));
    }
    return p;
  }

  Shell stop() {
    const Shell r = shell(fmt::format("PATH=\"$PATH:/usr/sbin\" {}/scripts/slurm-local stop {}",
                                      AGGLO_SOURCE_DIR, base_.string()));
    started_ = false;
    return r;
  }

  ~LocalSlurm() {
    if (started_) {
      const std::vector<pid_t> recorded = pids();
      stop();
      // Should stop have failed, end what is left by its recorded pid: nothing may outlive the
      // test.
      for (const pid_t pid : recorded)
        if (::kill(pid, 0) == 0) ::kill(pid, SIGKILL);
    }
    // The daemons' logs are kept for a failed test only.
    if (::testing::Test::HasFailure())
      std::printf("slurm-local's logs: %s/log/\n", base_.c_str());
    else
      fs::remove_all(base_);
  }

  fs::path conf() const { return base_ / "slurm.conf"; }

 private:
  fs::path base_;
  bool started_ = false;
};

// Waits (bounded) until the job has ended; its final state, or "" after `limit`. squeue's exit
// status is checked: it prints nothing too when slurmctld is down.
std::string wait_for_job(const std::string& job, std::chrono::seconds limit, std::string& log) {
  const auto deadline = Clock::now() + limit;
  while (Clock::now() < deadline) {
    const Shell q = shell("squeue --noheader --states=all --jobs=" + job + " --format=%T");
    if (q.exit_code != 0) {
      log = "squeue failed: " + q.output;
      return "";
    }
    std::string state = q.output;
    while (!state.empty() && std::isspace(static_cast<unsigned char>(state.back())))
      state.pop_back();
    if (!state.empty() && state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" &&
        state != "COMPLETING")
      return state;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  log = "job " + job + " still not ended after " + std::to_string(limit.count()) + " s";
  return "";
}

const char* const kTiny = test::kTinyStudy;

std::string study_args(const fs::path& dir, const std::string& name) {
  return fmt::format("--config {}/data/presets/quick.toml --config {}/tiny.toml --out {}/{}",
                     AGGLO_SOURCE_DIR, dir.string(), dir.string(), name);
}

// study.csv with the cells of the columns that time the machine (wall_seconds,
// particle_steps_per_second, granule_wall_seconds) emptied: everything else is a result of the
// seeds and must be the same bits whichever scheduler ran it.
std::string without_timings(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> timing;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream s(line);
    for (std::string c; std::getline(s, c, ',');)
      cells.push_back(c);
    if (header) {
      for (const std::string& c : cells)
        timing.push_back(c.find("wall_seconds") != std::string::npos ||
                         c.find("per_second") != std::string::npos);
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      out += i ? "," : "";
      out += i < timing.size() && timing[i] ? "-" : cells[i];
    }
    out += '\n';
  }
  return out;
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TEST(SlurmStudy, TinyStudyThroughSlurmEqualsLocalAndFailedPointIsResubmitted) {
  const std::string missing = missing_slurm_programs();
  if (!missing.empty()) {
    GTEST_SKIP() << "Slurm's packages are not installed (missing:" << missing
                 << "); scripts/setup installs slurmctld slurmd slurm-client munge";
  }
  const fs::path dir = ::testing::TempDir() + "agglo_slurm";
  fs::remove_all(dir);
  write_all(dir / "tiny.toml", kTiny);
  const bool gnuplot = on_path("gnuplot");
  const int ok = gnuplot ? 0 : 1;  // no gnuplot: no pictures, exit 1 (test_study.cpp)

  // A short base path: munge's socket path must fit a Unix socket address (108 bytes).
  LocalSlurm cluster(fmt::format("/tmp/agglo-slurm-test-{}", ::getpid()));
  auto t = Clock::now();
  const Shell started = cluster.start();
  ASSERT_EQ(started.exit_code, 0) << started.output;
  std::printf("slurm-local started in %.1f s\n", seconds_since(t));
  ::setenv("SLURM_CONF", cluster.conf().c_str(), 1);
  // sbatch, squeue and scancel are run by agglo-study and by this test.
  const std::string path =
      std::string(std::getenv("PATH") ? std::getenv("PATH") : "") + ":/usr/sbin";
  ::setenv("PATH", path.c_str(), 1);

  // The same study run by the local scheduler.
  t = Clock::now();
  const test::AppResult local = test::run_app("study", study_args(dir, "local"));
  ASSERT_EQ(local.exit_code, ok) << local.output;
  std::printf("tiny study, local scheduler: %.1f s\n", seconds_since(t));

  // Dry run: the scripts, nothing submitted.
  const std::string slurm_args = study_args(dir, "slurm") +
                                 " --scheduler slurm --set slurm.partition=local "
                                 "--set slurm.time_limit=00:20:00 "
                                 "--set 'slurm.extra=[\"--comment=agglo-test\"]'";
  const fs::path out = dir / "slurm";
  const test::AppResult dry = test::run_app("study", slurm_args + " --dry-run");
  ASSERT_EQ(dry.exit_code, 0) << dry.output;
  EXPECT_FALSE(fs::exists(out / "slurm/submissions.json"));
  const std::string stages_script = read_all(out / "slurm/stages.sbatch");
  const std::string points_script = read_all(out / "slurm/points.sbatch");
  EXPECT_NE(stages_script.find("#SBATCH --array=0,2\n"), std::string::npos) << stages_script;
  EXPECT_NE(points_script.find("#SBATCH --array=1,3\n"), std::string::npos) << points_script;
  for (const std::string& s : {stages_script, points_script}) {
    EXPECT_NE(s.find("#SBATCH --cpus-per-task=1\n"), std::string::npos) << s;
    EXPECT_NE(s.find("#SBATCH --partition=local\n"), std::string::npos) << s;
    EXPECT_NE(s.find("#SBATCH --time=00:20:00\n"), std::string::npos) << s;
    EXPECT_NE(s.find("#SBATCH --comment=agglo-test\n"), std::string::npos) << s;
  }
  EXPECT_NE(read_all(out / "slurm/aggregate.sbatch").find("--report-only"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "study.csv"));

  // Submitted for real: the stages array, the points array after it, the aggregation after both.
  t = Clock::now();
  const test::AppResult submitted = test::run_app("study", slurm_args);
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  EXPECT_NE(submitted.output.find("stages job "), std::string::npos) << submitted.output;
  EXPECT_NE(submitted.output.find("points job "), std::string::npos) << submitted.output;
  EXPECT_NE(submitted.output.find("aggregate job "), std::string::npos) << submitted.output;
  json submissions = read_json(out / "slurm/submissions.json");
  ASSERT_TRUE(submissions.is_array() && submissions.size() == 1) << submissions.dump();
  EXPECT_EQ(submissions[0]["stages"], json::array({0, 2}));
  EXPECT_EQ(submissions[0]["points"], json::array({1, 3}));
  std::string why;
  const std::string state =
      wait_for_job(submissions[0]["aggregate_job"], std::chrono::seconds(240), why);
  ASSERT_FALSE(state.empty()) << why << "\n" << shell("squeue --states=all").output;
  std::printf("tiny study through Slurm: %.1f s from submission to the aggregation's end\n",
              seconds_since(t));
  EXPECT_EQ(state, ok == 0 ? "COMPLETED" : "FAILED")
      << read_all(out / ("slurm/logs/agglo-aggregate_" +
                         submissions[0]["aggregate_job"].get<std::string>() + ".log"));

  // Same seeds, same numbers: the table (but for the timing columns) and the figures' data.
  const std::string local_csv = read_all(dir / "local/study.csv");
  ASSERT_FALSE(local_csv.empty());
  EXPECT_EQ(without_timings(read_all(out / "study.csv")), without_timings(local_csv));
  for (const char* fig : {"fig3_stress_strain", "fig4_peak_vs_friction", "fig5_size_ratio"}) {
    EXPECT_EQ(read_all(out / (std::string(fig) + ".dat")),
              read_all(dir / "local" / (std::string(fig) + ".dat")))
        << fig;
    if (gnuplot) {
      EXPECT_EQ(read_all(out / (std::string(fig) + ".png")),
                read_all(dir / "local" / (std::string(fig) + ".png")))
          << fig;
    }
  }
  // The followers used their leader's packing rather than making their own.
  EXPECT_NE(read_all(out / "runs/sr2/s0/mu0.60/agglo-run.log").find("reusing the packing"),
            std::string::npos);
  EXPECT_EQ(read_json(out / "runs/sr1/s0/mu0.60/slurm_task.json")["exit_code"], 0);

  // A second submission of a submitted folder needs --resume.
  const test::AppResult twice = test::run_app("study", slurm_args);
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_NE(twice.output.find("--resume"), std::string::npos) << twice.output;

  // A point made to fail: a damaged granule in a follower whose compression must be redone.
  const fs::path bad = out / "runs/sr2/s0/mu0.60";
  const std::string good_granule = read_all(bad / "granule/granule.xyzr");
  write_all(bad / "granule/granule.xyzr", "# id x y z radius\n1 0 0 zero 1e-6\n");
  fs::remove_all(bad / "compress");
  const test::AppResult resumed = test::run_app("study", slurm_args + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("submitted 1 of the 4 points"), std::string::npos)
      << resumed.output;
  submissions = read_json(out / "slurm/submissions.json");
  ASSERT_EQ(submissions.size(), 2u);
  EXPECT_EQ(submissions[1]["stages"], json::array());
  EXPECT_EQ(submissions[1]["points"], json::array({3}));
  const std::string aggregate = submissions[1]["aggregate_job"];
  EXPECT_EQ(wait_for_job(aggregate, std::chrono::seconds(120), why), "FAILED") << why;
  // The aggregation reports the point, its exit code and its error; the others stand.
  const json study = read_json(out / "study.json");
  ASSERT_EQ(study["failures"].size(), 1u) << study["failures"].dump(2);
  EXPECT_EQ(study["failures"][0]["run"], "sr2/s0/mu0.60");
  EXPECT_EQ(study["failures"][0]["exit_code"], 2);  // agglo-compress: bad input file
  EXPECT_NE(study["failures"][0]["message"].get<std::string>().find("granule.xyzr"),
            std::string::npos);
  const std::string aggregate_log =
      read_all(out / ("slurm/logs/agglo-aggregate_" + aggregate + ".log"));
  EXPECT_NE(aggregate_log.find("sr2/s0/mu0.60: exit 2"), std::string::npos) << aggregate_log;
  EXPECT_NE(aggregate_log.find("1 of 4 points failed"), std::string::npos) << aggregate_log;
  EXPECT_NE(read_all(out / "report.md").find("## Failed points"), std::string::npos);
  const std::string partial = read_all(out / "study.csv");
  EXPECT_EQ(std::count(partial.begin(), partial.end(), '\n'), 4);  // header, the three that stand

  // Repaired (the group's granule given back), --resume submits that point alone again, and
  // the table is the local one again.
  write_all(bad / "granule/granule.xyzr", good_granule);
  const test::AppResult repaired = test::run_app("study", slurm_args + " --resume");
  ASSERT_EQ(repaired.exit_code, 0) << repaired.output;
  submissions = read_json(out / "slurm/submissions.json");
  ASSERT_EQ(submissions.size(), 3u);
  EXPECT_EQ(submissions[2]["points"], json::array({3}));
  EXPECT_EQ(wait_for_job(submissions[2]["aggregate_job"], std::chrono::seconds(120), why),
            ok == 0 ? "COMPLETED" : "FAILED")
      << why;
  EXPECT_EQ(without_timings(read_all(out / "study.csv")), without_timings(local_csv));
  EXPECT_EQ(read_json(out / "study.json")["failures"], json::array());

  // Nothing of the cluster outlives it.
  const std::vector<pid_t> daemons = cluster.pids();
  EXPECT_GE(daemons.size(), 3u);
  const Shell stopped = cluster.stop();
  EXPECT_EQ(stopped.exit_code, 0) << stopped.output;
  for (const pid_t pid : daemons)
    EXPECT_NE(::kill(pid, 0), 0) << "process " << pid << " of the cluster still runs";
}

TEST(SlurmStudy, BadSlurmKeysAreRefusedNamingTheKey) {
  const fs::path dir = ::testing::TempDir() + "agglo_slurm_bad";
  fs::remove_all(dir);
  write_all(dir / "tiny.toml", kTiny);
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"--scheduler slurm --dry-run --set slurm.time_limit=soon", "slurm.time_limit"},
      {"--scheduler slurm --dry-run --set 'slurm.partition=\"a b\"'", "slurm.partition"},
      {"--scheduler slurm --dry-run --set 'slurm.extra=[\"--mem=1G\", \"--array=0-3\"]'",
       "slurm.extra[1]"},
      {"--scheduler slurm --dry-run --set 'slurm.extra=[\"mem=1G\"]'", "slurm.extra[0]"},
      {"--scheduler slurm --dry-run --set 'slurm.extra=[\"#SBATCH -c4\"]'", "slurm.extra[0]"},
      {"--scheduler slurm --dry-run --threads 0", "--threads"},
      {"--dry-run", "--dry-run"},
      {"--scheduler pbs", "--scheduler"},
  };
  for (const Case& c : cases) {
    const test::AppResult r = test::run_app("study", study_args(dir, "out") + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out/slurm")) << c.args;
  }
}

}  // namespace
}  // namespace agglo
