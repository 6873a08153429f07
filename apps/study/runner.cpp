#include "runner.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/setup/run_summary.hpp"
#include "progress.hpp"
#include "spawn.hpp"

namespace agglo::study {

namespace fs = std::filesystem;
using State = Outcome::State;
using Clock = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_signals_seen = 0;
extern "C" void on_signal(int s) {
  g_signal = s;
  g_signals_seen = g_signals_seen + 1;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return in ? s.str() : std::string();
}

std::string clock_text(double seconds) {
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{:02}:{:02}", s / 60, s % 60);
}

std::optional<fs::file_time_type> modified(const fs::path& path) {
  std::error_code ec;
  const auto t = fs::last_write_time(path, ec);
  if (ec) return std::nullopt;
  return t;
}

// Strain reached by a running compression: the last row of its series.csv (read from the end,
// so polling stays cheap on long series).
double last_strain(const fs::path& series) {
  std::ifstream in(series, std::ios::binary);
  std::string header;
  if (!std::getline(in, header)) return 0;
  int column = -1, i = 0;
  std::istringstream names(header);
  for (std::string name; std::getline(names, name, ','); ++i)
    if (name == "strain") column = i;
  if (column < 0) return 0;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - 8192));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::istringstream cells(last);
  std::string cell;
  for (i = 0; std::getline(cells, cell, ','); ++i)
    if (i == column) return std::strtod(cell.c_str(), nullptr);
  return 0;
}

struct Running {
  std::size_t point = 0;
  pid_t pid = 0;
  Clock::time_point start;
  std::optional<fs::file_time_type> summary_before;
  std::uintmax_t log_offset = 0;
};

class Runner {
 public:
  Runner(const Grid& grid, const Config& config, const RunnerOptions& options)
      : grid_(grid),
        config_(config),
        options_(options),
        outcomes_(grid.points.size()),
        terminal_(::isatty(STDERR_FILENO) == 1),
        progress_("agglo-study", 1.0, options.quiet) {
    for (const Point& p : grid.points)
      presumed_done_.push_back(fs::exists(dir(p) / p.summary_file()));
    source_ = stage_sources(grid, options.runs_dir);
  }

  RunnerResult run() {
    struct sigaction action = {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
    int forwarded = 0;
    for (;;) {
      if (g_signals_seen != forwarded) {
        forwarded = g_signals_seen;
        for (const Running& r : running_)
          ::kill(r.pid, g_signal);
      }
      while (g_signal == 0 && static_cast<int>(running_.size()) < options_.jobs) {
        const std::optional<std::size_t> next = next_ready();
        if (!next) break;
        launch(*next);
      }
      if (running_.empty() && (g_signal != 0 || !next_ready())) break;
      if (!reap()) {
        show_progress();
        const timespec pause{0, 100'000'000};  // a signal cuts it short
        ::nanosleep(&pause, nullptr);
      }
    }
    for (Outcome& o : outcomes_)
      if (o.state == State::pending) {
        o.state = State::interrupted;
        o.message = "not started: the study was interrupted";
      }
    progress_.finish(counts());
    return {outcomes_, g_signal};
  }

 private:
  fs::path dir(const Point& p) const { return options_.runs_dir / p.name; }

  // The points that make their group's stages first: every packing starts as early as it can, so
  // a grid point whose packing or granule fails is known within the first minutes, not at the end
  // of a long study.
  std::optional<std::size_t> next_ready() const {
    for (const Point& p : grid_.points)
      if (source_[p.index] == p.index && outcomes_[p.index].state == State::pending) return p.index;
    for (const Point& p : grid_.points) {
      if (outcomes_[p.index].state != State::pending) continue;
      const State source = outcomes_[source_[p.index]].state;
      if (source != State::pending && source != State::running) return p.index;
    }
    return std::nullopt;
  }

  void launch(std::size_t index) {
    const Point& p = grid_.points[index];
    Outcome& outcome = outcomes_[index];
    const fs::path run = dir(p);
    try {
      if (finished_as_configured(run, config_, p)) {
        outcome.state = State::already_done;
        return;
      }
      if (std::string why = ready_point(options_.runs_dir, p, grid_.points[source_[index]]);
          !why.empty()) {
        outcome.state = State::not_run;
        outcome.message = std::move(why);
        event(fmt::format("{} {}", p.name, outcome.message));
        return;
      }
      Running r;
      r.point = index;
      r.start = Clock::now();
      r.summary_before = modified(run / p.summary_file());
      r.log_offset = prepare_point(run, config_, p);
      r.pid = spawn_agglo_run(options_.agglo_run, run, p, options_.threads_per_job);
      running_.push_back(r);
      outcome.state = State::running;
    } catch (const std::exception& e) {
      outcome.state = State::failed;
      outcome.exit_code = 1;
      outcome.message = e.what();
      event(fmt::format("{} FAILED to start: {}", p.name, e.what()));
    }
  }

  // Collects one ended agglo-run, if any; true if it did.
  bool reap() {
    for (std::size_t k = 0; k < running_.size(); ++k) {
      int status = 0;
      const pid_t pid = ::waitpid(running_[k].pid, &status, WNOHANG);
      if (pid != running_[k].pid) continue;
      const Running r = running_[k];
      running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(k));
      finish(r, WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
      return true;
    }
    return false;
  }

  void finish(const Running& r, int code) {
    const Point& p = grid_.points[r.point];
    Outcome& o = outcomes_[r.point];
    o.exit_code = code;
    o.seconds = std::chrono::duration<double>(Clock::now() - r.start).count();
    const fs::path summary = dir(p) / p.summary_file();
    const fs::path log = dir(p) / kRunLog;
    if (code != 0 && (g_signal != 0 || code == 130 || code == 143)) {
      o.state = State::interrupted;
      o.message = fmt::format("interrupted (exit {})", code);
      event(fmt::format("{} interrupted; rerun the study to resume it", p.name));
    } else if (code != 0) {
      o.state = State::failed;
      o.message = fmt::format("exit {}: {}", code, failure_line(log, r.log_offset));
      event(fmt::format("{} FAILED ({}); log: {}", p.name, o.message, log.string()));
    } else if (!fs::exists(summary)) {
      o.state = State::failed;
      o.message = "agglo-run ended without " + p.summary_file();
      event(fmt::format("{} FAILED: {}", p.name, o.message));
    } else if (r.summary_before && modified(summary) == r.summary_before) {
      o.state = State::already_done;
    } else {
      o.state = State::ran;
      const nlohmann::json j = nlohmann::json::parse(read_text(summary), nullptr, false);
      if (p.impact) {
        const auto number = [&j](const char* key) {
          return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                                                        : NAN;
        };
        event(fmt::format("{} done in {}: damage ratio {:.4g}, largest fragment {:.4g}", p.name,
                          clock_text(o.seconds), number("damage_ratio"),
                          number("largest_fragment_mass_fraction")));
      } else {
        const RunSummary s = RunSummary::from_json(j);
        event(fmt::format("{} done in {}: peak sigma/sigma_c {:.4g} at strain {:.4g}", p.name,
                          clock_text(o.seconds), s.peak_stress_ratio, s.peak_strain));
      }
    }
  }

  // One line about one point; on a terminal it first clears the progress bar it overwrites.
  void event(const std::string& text) const {
    if (options_.quiet) return;
    fmt::print(stderr, "{}agglo-study: {}\n", terminal_ ? "\r\033[K" : "", text);
  }

  std::string counts() const {
    int done = 0, failed = 0, skipped = 0;
    for (const Outcome& o : outcomes_) {
      done += o.finished();
      failed += o.state == State::failed || o.state == State::not_run;
      skipped += o.state == State::already_done;
    }
    return fmt::format("{}/{} points done ({} already finished), {} running, {} failed", done,
                       outcomes_.size(), skipped, running_.size(), failed);
  }

  // The fraction passed to Progress counts only the work of this invocation: points found finished
  // (or presumed so, for those not yet reached) weigh nothing, a running compression weighs the
  // strain it has reached, so the ETA is not fooled by a resumed study's instant skips.
  void show_progress() {
    if (options_.quiet) return;
    const auto now = Clock::now();
    if (now - last_estimate_ < std::chrono::seconds(terminal_ ? 1 : 5)) return;
    last_estimate_ = now;
    double work = 0, done = 0;
    for (const Point& p : grid_.points) {
      const Outcome& o = outcomes_[p.index];
      if (o.state == State::pending) {
        work += presumed_done_[p.index] ? 0.0 : 1.0;
      } else if (o.state == State::ran || o.state == State::failed) {
        work += 1;
        done += 1;
      }
    }
    for (const Running& r : running_) {
      work += 1;
      // A compression's strain tells how far it is; an impact's end is known only when reached.
      const Point& p = grid_.points[r.point];
      if (p.impact) continue;
      const double strain = last_strain(dir(p) / "compress/series.csv");
      done += std::clamp(strain / options_.strain_max, 0.0, 1.0);
    }
    progress_.update(work > 0 ? done / work : 0.0, counts());
  }

  const Grid& grid_;
  const Config& config_;
  const RunnerOptions& options_;
  std::vector<Outcome> outcomes_;
  std::vector<bool> presumed_done_;
  std::vector<std::size_t> source_;  // stage_sources: whose packing and granule each point takes
  std::vector<Running> running_;
  bool terminal_;
  app::Progress progress_;
  Clock::time_point last_estimate_{};
};

}  // namespace

bool has_stages(const fs::path& run) {
  return fs::exists(run / "pack/inputs.toml") && fs::exists(run / "granule/inputs.toml");
}

// The copy goes to a temporary name first, so an interrupted copy is never taken for a finished
// stage.
void share_stages(const fs::path& leader, const fs::path& follower) {
  for (const char* stage : {"pack", "granule"}) {
    const std::string inputs = read_text(leader / stage / "inputs.toml");
    if (!inputs.empty() &&
        same_configuration_text(read_text(follower / stage / "inputs.toml"), inputs))
      continue;
    const fs::path partial = follower / (std::string(stage) + ".partial");
    fs::remove_all(partial);
    fs::copy(leader / stage, partial, fs::copy_options::recursive);
    fs::remove_all(follower / stage);
    fs::rename(partial, follower / stage);
  }
}

std::vector<std::size_t> stage_sources(const Grid& grid, const fs::path& runs_dir) {
  std::vector<std::size_t> source(grid.points.size());
  for (const Point& p : grid.points)
    source[p.index] = p.leader;
  for (const Point& leader : grid.points) {
    if (!leader.is_leader()) continue;
    const auto finished = [&](const Point& p) {
      return fs::exists(runs_dir / p.name / p.summary_file());
    };
    if (has_stages(runs_dir / leader.name) || !finished(leader)) continue;
    std::optional<std::size_t> with_stages, unfinished;
    for (const Point& p : grid.points) {
      if (p.leader != leader.index) continue;
      if (!with_stages && has_stages(runs_dir / p.name)) with_stages = p.index;
      if (!unfinished && !finished(p) && !p.keeps_granule()) unfinished = p.index;
    }
    const std::optional<std::size_t> chosen = with_stages ? with_stages : unfinished;
    if (!chosen) continue;
    for (const Point& p : grid.points)
      if (p.leader == leader.index) source[p.index] = *chosen;
  }
  return source;
}

std::string ready_point(const fs::path& runs_dir, const Point& p, const Point& source) {
  const fs::path run = runs_dir / p.name;
  fs::create_directories(run);
  if (source.index == p.index) return {};
  if (has_stages(runs_dir / source.name)) {
    share_stages(runs_dir / source.name, run);
  } else if (!has_stages(run) && !fs::exists(runs_dir / source.name / source.summary_file())) {
    return fmt::format("not run: the packing or granule of its group failed (see {}/{})",
                       source.name, kRunLog);
  }
  // A source finished without its stages leaves the point to make its own with agglo-run (the
  // group's seed, so the same bits).
  return {};
}

namespace {

// A point's configuration as the comparison of finished_as_configured sees it: the threads, the
// study's scheduling and Slurm's settings change no result, and the text is written anew by this
// build (a key added since, at its default, is no difference).
std::string results_relevant_text(Config c) {
  c.run.threads = 0;
  c.study = no_study();
  c.slurm = SlurmConfig{};
  return to_toml(c);
}

}  // namespace

bool finished_as_configured(const fs::path& run, const Config& config, const Point& p) {
  if (!fs::exists(run / p.summary_file())) return false;
  const fs::path recorded = run / kPointConfig;
  const std::string text = read_text(recorded);
  if (text.empty()) return false;
  try {
    return results_relevant_text(parse_config(text, recorded.string())) ==
           results_relevant_text(point_config(config, p));
  } catch (const InputError&) {
    return false;  // unreadable: agglo-run decides
  }
}

std::uintmax_t prepare_point(const fs::path& run, const Config& config, const Point& p) {
  const fs::path point_file = run / kPointConfig;
  io::write_file_atomically(point_file.string(), [&](std::ostream& s) {
    s << "# Written by agglo-study: the study's configuration at the point " << p.name << "\n"
      << to_toml(point_config(config, p));
  });
  const fs::path log = run / kRunLog;
  {
    std::ofstream header(log, std::ios::app);
    const std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", std::localtime(&now));
    header << "=== agglo-study " << stamp << ": " << p.name << ", seed " << p.seed << "\n";
  }
  return fs::file_size(log);
}

pid_t spawn_agglo_run(const fs::path& agglo_run, const fs::path& run, const Point& point,
                      int threads) {
  const fs::path log = run / kRunLog;
  std::vector<std::string> args = {agglo_run.string(),
                                   "--config",
                                   (run / kPointConfig).string(),
                                   "--threads",
                                   std::to_string(threads),
                                   "--out",
                                   run.string()};
  if (point.keeps_granule()) args.push_back("--keep-granule");
  pid_t pid = 0;
  const int error = app::spawn_logged(args, log, {}, pid);
  if (error != 0) throw RunError(fmt::format("cannot start {}: {}", args[0], std::strerror(error)));
  return pid;
}

// The last "error:" line agglo-run and its stages wrote since `offset`, else the last line.
std::string failure_line(const fs::path& log, std::uintmax_t offset) {
  std::ifstream in(log, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  std::string line, last, error;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    if (line.find("error:") != std::string::npos) error = line;
  }
  return error.empty() ? last : error;
}

RunnerResult run_points(const Grid& grid, const Config& config, const RunnerOptions& options) {
  return Runner(grid, config, options).run();
}

}  // namespace agglo::study
