#include "slurm.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/io/atomic_file.hpp"

extern char** environ;

namespace agglo::study {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kSubmissions = "submissions.json";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return in ? s.str() : std::string();
}

void write_text(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path.string(), [&](std::ostream& s) { s << text; });
}

json read_json(const fs::path& path) {
  const std::string text = read_text(path);
  return text.empty() ? json() : json::parse(text, nullptr, false);
}

// A word for a bash script, quoted so that no character of it is special.
std::string shell_quote(const std::string& word) {
  std::string q = "'";
  for (const char c : word)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// "0-3,5,7-8": Slurm's --array takes ranges, which keeps the line short for a large grid.
std::string array_spec(const std::vector<std::size_t>& indices) {
  std::string spec;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1)
      ++j;
    if (!spec.empty()) spec += ',';
    spec += j == i ? fmt::format("{}", indices[i]) : fmt::format("{}-{}", indices[i], indices[j]);
    i = j + 1;
  }
  return spec;
}

struct Captured {
  int exit_code = -1;
  std::string out, err;
};

// Runs a Slurm client command (looked up on PATH) and collects what it printed. Its stderr goes
// to a temporary file rather than a second pipe, so neither stream can fill up and stall it.
Captured capture(const std::vector<std::string>& args) {
  Captured c;
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw RunError("cannot create a pipe");
  char err_name[] = "/tmp/agglo-study-slurm-XXXXXX";
  const int err_fd = ::mkstemp(err_name);
  if (err_fd < 0) {
    ::close(out[0]);
    ::close(out[1]);
    throw RunError("cannot create a temporary file in /tmp");
  }
  ::unlink(err_name);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (std::string& a : copy)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&files, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&files, err_fd, STDERR_FILENO);
  pid_t pid = 0;
  const int error = ::posix_spawnp(&pid, argv[0], &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  ::close(out[1]);
  if (error != 0) {
    ::close(out[0]);
    ::close(err_fd);
    throw RunError(
        fmt::format("cannot run {}: {} (is Slurm's client, Debian package "
                    "slurm-client, installed and on PATH?)",
                    args[0], std::strerror(error)));
  }
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(out[0], buffer, sizeof buffer);
    if (n > 0) {
      c.out.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  ::lseek(err_fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(err_fd, buffer, sizeof buffer)) > 0;)
    c.err.append(buffer, static_cast<std::size_t>(n));
  ::close(err_fd);
  return c;
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.pop_back();
  std::size_t first = 0;
  while (first < s.size() && std::isspace(static_cast<unsigned char>(s[first])))
    ++first;
  return s.substr(first);
}

std::string user_name() {
  const passwd* pw = ::getpwuid(::getuid());
  return pw ? pw->pw_name : std::to_string(::getuid());
}

// The job ids of the last submission still known to Slurm as pending or running (squeue lists
// only those). squeue's exit status is checked: it prints nothing too when slurmctld is down.
std::vector<std::string> still_queued(const json& submission) {
  std::set<std::string> ours;
  for (const char* key : {"stages_job", "points_job", "aggregate_job"})
    if (submission.contains(key) && submission[key].is_string())
      ours.insert(submission[key].get<std::string>());
  if (ours.empty()) return {};
  const Captured q = capture({"squeue", "--noheader", "--user=" + user_name(), "--format=%F"});
  if (q.exit_code != 0)
    throw RunError(fmt::format(
        "cannot ask Slurm whether the previous submission (jobs {}) is still queued: squeue "
        "failed (exit {}): {}",
        fmt::join(ours, ", "), q.exit_code, trimmed(q.err)));
  std::set<std::string> queued;
  std::istringstream lines(q.out);
  for (std::string line; std::getline(lines, line);)
    if (ours.count(trimmed(line))) queued.insert(trimmed(line));
  return {queued.begin(), queued.end()};
}

std::string tasks(std::size_t n) {
  return fmt::format("{} task{}", n, n == 1 ? "" : "s");
}

std::string sbatch_line(const std::string& option) {
  return "#SBATCH " + option + "\n";
}

// The #SBATCH lines every job of the study carries: the [slurm] section.
std::string site_lines(const SlurmConfig& slurm) {
  std::string s;
  if (!slurm.partition.empty()) s += sbatch_line("--partition=" + slurm.partition);
  if (!slurm.account.empty()) s += sbatch_line("--account=" + slurm.account);
  if (!slurm.time_limit.empty()) s += sbatch_line("--time=" + slurm.time_limit);
  for (const std::string& e : slurm.extra)
    s += (e.rfind("#SBATCH", 0) == 0 ? e : "#SBATCH " + e) + "\n";
  return s;
}

std::string task_script(const std::string& job_name, const std::string& what,
                        const std::vector<std::size_t>& indices, const Config& config,
                        const SlurmSubmitOptions& o) {
  const fs::path dir = o.study_dir;
  std::string s = "#!/bin/bash\n";
  s += fmt::format("# Written by agglo-study for the study in {}:\n# {}.\n", dir.string(), what);
  s += "# One array task per grid point; SLURM_ARRAY_TASK_ID is the point's index in the grid\n"
       "# (slurm/points.tsv names them). Each task gives its point the packing and granule of its\n"
       "# (size ratio, sample) group, runs agglo-run for it and records its exit code in\n"
       "# runs/<point>/slurm_task.json, which the aggregation job reports.\n";
  s += sbatch_line("--job-name=" + job_name);
  s += sbatch_line("--array=" + array_spec(indices));
  s += sbatch_line("--ntasks=1");
  s += sbatch_line(fmt::format("--cpus-per-task={}", o.threads));
  s += sbatch_line("--chdir=" + dir.string());
  s += sbatch_line("--output=" + (dir / "slurm/logs/%x_%A_%a.log").string());
  s += site_lines(config.slurm);
  s += fmt::format("exec {} --slurm-task --config {} --out {} --threads {}\n",
                   shell_quote(o.agglo_study.string()), shell_quote((dir / "config.toml").string()),
                   shell_quote(dir.string()), o.threads);
  return s;
}

std::string aggregate_script(const Config& config, const SlurmSubmitOptions& o) {
  const fs::path dir = o.study_dir;
  std::string s = "#!/bin/bash\n";
  s += fmt::format(
      "# Written by agglo-study for the study in {}: the tables, figures and report from the\n"
      "# runs finished so far, with the points that failed and their exit codes.\n",
      dir.string());
  s += sbatch_line("--job-name=agglo-aggregate");
  s += sbatch_line("--ntasks=1");
  s += sbatch_line("--cpus-per-task=1");
  s += sbatch_line("--chdir=" + dir.string());
  s += sbatch_line("--output=" + (dir / "slurm/logs/%x_%j.log").string());
  s += site_lines(config.slurm);
  s += fmt::format("exec {} --report-only --config {} --out {} --gnuplot {}\n",
                   shell_quote(o.agglo_study.string()), shell_quote((dir / "config.toml").string()),
                   shell_quote(dir.string()), shell_quote(o.gnuplot));
  return s;
}

// sbatch --parsable prints "<job id>" or "<job id>;<cluster>".
std::string submit(const std::vector<std::string>& args) {
  const Captured c = capture(args);
  const std::string id = trimmed(c.out.substr(0, c.out.find(';')));
  if (c.exit_code != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw RunError(fmt::format("{} failed (exit {}): {}", fmt::join(args, " "), c.exit_code,
                               trimmed(c.err + c.out)));
  return id;
}

volatile std::sig_atomic_t g_child = 0;
extern "C" void forward_to_child(int s) {
  if (g_child > 0) ::kill(static_cast<pid_t>(g_child), s);
}

const char* env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

}  // namespace

void check_slurm_config(const SlurmConfig& slurm) {
  const auto word = [](const std::string& value, const char* key, const char* what) {
    for (const char c : value)
      if (std::isspace(static_cast<unsigned char>(c)) ||
          std::iscntrl(static_cast<unsigned char>(c)))
        throw InputError(fmt::format("slurm.{}: \"{}\" holds a space or control character; give {}",
                                     key, value, what));
  };
  word(slurm.partition, "partition", "a partition name (or several separated by commas)");
  word(slurm.account, "account", "an account name");
  // The formats sbatch --time accepts (man sbatch).
  static const std::regex time(
      R"(\d+|\d+:\d+|\d+:\d+:\d+|\d+-\d+|\d+-\d+:\d+|\d+-\d+:\d+:\d+|UNLIMITED|INFINITE|unlimited|infinite)");
  if (!slurm.time_limit.empty() && !std::regex_match(slurm.time_limit, time))
    throw InputError(fmt::format(
        "slurm.time_limit: \"{}\" is not a Slurm time; give minutes, MM:SS, HH:MM:SS, D-HH, "
        "D-HH:MM or D-HH:MM:SS (e.g. \"02:00:00\")",
        slurm.time_limit));
  // Options agglo-study sets itself: a second value would silently change what a task runs.
  // clang-format off
  static const char* kOwn[] = {"--array", "--dependency", "--output", "--error", "--chdir",
                               "--job-name", "--cpus-per-task", "--ntasks",
                               "-a", "-d", "-o", "-e", "-D", "-J", "-c", "-n"};
  // clang-format on
  for (std::size_t i = 0; i < slurm.extra.size(); ++i) {
    const std::string& line = slurm.extra[i];
    const std::string key = fmt::format("slurm.extra[{}]", i);
    if (line.find_first_of("\n\r") != std::string::npos)
      throw InputError(fmt::format("{}: holds a line break; give one #SBATCH option a line", key));
    std::string option = trimmed(line.rfind("#SBATCH", 0) == 0 ? line.substr(7) : line);
    if (option.empty() || option[0] != '-')
      throw InputError(fmt::format(
          "{}: \"{}\" is no sbatch option; give e.g. \"--mem=4G\" or \"#SBATCH --qos=short\"", key,
          line));
    // "--name=value", "--name value", "-x value" or "-xvalue".
    const std::string name = option.rfind("--", 0) == 0
                                 ? option.substr(0, option.find_first_of("= \t"))
                                 : option.substr(0, 2);
    for (const char* own : kOwn)
      if (name == own)
        throw InputError(fmt::format(
            "{}: \"{}\" is set by agglo-study itself (array, dependency, log files, folder, job "
            "name, CPUs from study.threads_per_job); leave it out",
            key, line));
  }
}

int submit_to_slurm(const Grid& grid, const Config& config, const SlurmSubmitOptions& o) {
  const fs::path dir = o.study_dir, runs = dir / "runs", slurm_dir = dir / "slurm";
  json submissions = read_json(slurm_dir / kSubmissions);
  if (!submissions.is_array()) submissions = json::array();
  if (!o.dry_run && !submissions.empty()) {
    const json& last = submissions.back();
    if (!o.resume)
      throw InputError(fmt::format(
          "{} was already submitted to Slurm (jobs {}, {}, {}); --resume submits the points "
          "still missing",
          dir.string(), last.value("stages_job", "-"), last.value("points_job", "-"),
          last.value("aggregate_job", "-")));
    const std::vector<std::string> queued = still_queued(last);
    if (!queued.empty())
      throw RunError(fmt::format(
          "the previous submission is still queued or running (jobs {}); wait for it to end "
          "(squeue -j {}) or cancel it (scancel {}) before --resume",
          fmt::join(queued, ", "), fmt::join(queued, ","), fmt::join(queued, " ")));
  }

  // The points to run: those without a finished compression. A group whose stage source
  // (stage_sources: the leader, or the first point to run where the leader's records hold no
  // stages) has no packing and granule yet gets it into the stages array; the rest wait for it.
  std::vector<std::size_t> stages, points;
  std::set<std::size_t> sources_to_make;
  const std::vector<std::size_t> source = stage_sources(grid, runs);
  for (const Point& p : grid.points) {
    if (fs::exists(runs / p.name / p.summary_file())) continue;
    const Point& s = grid.points[source[p.index]];
    // A source still to run goes first, stages or not, when it is not its group's leader: each
    // task finds its source again (stage_sources() on the folder), and a follower that holds
    // stale stages, packing anew beside its group's tasks, would have no stages for a while.
    if (!fs::exists(runs / s.name / s.summary_file()) &&
        (!has_stages(runs / s.name) || !s.is_leader()))
      sources_to_make.insert(s.index);
  }
  for (const Point& p : grid.points) {
    if (sources_to_make.count(p.index)) {
      stages.push_back(p.index);
    } else if (!fs::exists(runs / p.name / p.summary_file())) {
      points.push_back(p.index);
    }
  }
  if (stages.empty() && points.empty()) {
    if (!o.quiet)
      fmt::print(
          "agglo-study: every point of {} is finished: nothing to submit (agglo-study "
          "--report-only rebuilds the tables)\n",
          dir.string());
    return 0;
  }

  fs::create_directories(slurm_dir / "logs");
  std::string tsv = "index\tpoint\tsize_ratio\tsample\tfriction\tseed";
  tsv += grid.impacts() ? "\timpact_velocity\timpact_angle\n" : "\n";
  for (const Point& p : grid.points)
    tsv += fmt::format("{}\t{}\t{}\t{}\t{}\t{}{}\n", p.index, p.name, p.size_ratio, p.sample,
                       p.friction, p.seed,
                       p.impact ? fmt::format("\t{}\t{}", p.impact_velocity, p.impact_angle) : "");
  write_text(slurm_dir / "points.tsv", tsv);
  const fs::path stages_script = slurm_dir / "stages.sbatch",
                 points_script = slurm_dir / "points.sbatch",
                 aggregate = slurm_dir / "aggregate.sbatch";
  fs::remove(stages_script);
  fs::remove(points_script);
  if (!stages.empty())
    write_text(stages_script,
               task_script("agglo-stages",
                           "the point of each (size ratio, sample) group that makes the "
                           "group's packing and granule",
                           stages, config, o));
  if (!points.empty())
    write_text(points_script,
               task_script("agglo-points",
                           "the other grid points, each with its group's packing and granule",
                           points, config, o));
  write_text(aggregate, aggregate_script(config, o));
  for (const fs::path& f : {stages_script, points_script, aggregate})
    if (fs::exists(f))
      fs::permissions(f, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                      fs::perm_options::add);

  const std::string after_stages = "afterany:<stages job>";
  if (o.dry_run) {
    fmt::print("agglo-study: dry run, nothing submitted; scripts in {}/:\n", slurm_dir.string());
    if (!stages.empty())
      fmt::print("  sbatch --parsable {}    ({})\n", stages_script.string(), tasks(stages.size()));
    if (!points.empty())
      fmt::print("  sbatch --parsable {}{}    ({})\n",
                 stages.empty() ? "" : "--dependency=" + after_stages + " ", points_script.string(),
                 tasks(points.size()));
    fmt::print("  sbatch --parsable --dependency=afterany:<the jobs above> {}\n",
               aggregate.string());
    return 0;
  }

  std::vector<std::string> submitted;
  json record = {{"submitted", static_cast<long long>(std::time(nullptr))},
                 {"stages", stages},
                 {"points", points}};
  try {
    if (!stages.empty()) {
      record["stages_job"] = submit({"sbatch", "--parsable", stages_script.string()});
      submitted.push_back(record["stages_job"]);
    }
    if (!points.empty()) {
      std::vector<std::string> args = {"sbatch", "--parsable"};
      if (!stages.empty()) args.push_back("--dependency=afterany:" + submitted.back());
      args.push_back(points_script.string());
      record["points_job"] = submit(args);
      submitted.push_back(record["points_job"]);
    }
    record["aggregate_job"] = submit(
        {"sbatch", "--parsable", fmt::format("--dependency=afterany:{}", fmt::join(submitted, ":")),
         aggregate.string()});
  } catch (const RunError& e) {
    // No half submission: arrays without their aggregation would run and report nothing.
    if (!submitted.empty()) {
      std::vector<std::string> cancel = {"scancel"};
      cancel.insert(cancel.end(), submitted.begin(), submitted.end());
      capture(cancel);
    }
    throw RunError(fmt::format(
        "{}{}", e.what(),
        submitted.empty()
            ? std::string()
            : fmt::format(" (cancelled jobs {} submitted before it)", fmt::join(submitted, ", "))));
  }
  submissions.push_back(record);
  write_text(slurm_dir / kSubmissions, submissions.dump(2) + "\n");

  std::vector<std::string> all = submitted;
  all.push_back(record["aggregate_job"]);
  fmt::print("agglo-study: submitted {} of the {} points to Slurm (scripts in {}/):\n",
             stages.size() + points.size(), grid.points.size(), slurm_dir.string());
  if (!stages.empty())
    fmt::print(
        "  stages job {} ({}: each group's packing, granule and the point that makes them)\n",
        record["stages_job"].get<std::string>(), tasks(stages.size()));
  if (!points.empty())
    fmt::print("  points job {} ({}{})\n", record["points_job"].get<std::string>(),
               tasks(points.size()),
               stages.empty() ? "" : ", after job " + record["stages_job"].get<std::string>());
  fmt::print("  aggregate job {} (after jobs {}, whatever their outcome)\n",
             record["aggregate_job"].get<std::string>(), fmt::join(submitted, ", "));
  fmt::print("follow with: squeue -j {}; results in {}/ when job {} has ended\n",
             fmt::join(all, ","), dir.string(), record["aggregate_job"].get<std::string>());
  return 0;
}

int run_slurm_task(const Grid& grid, const Config& config, const RunnerOptions& options) {
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (!task || !*task)
    throw InputError(
        "--slurm-task: SLURM_ARRAY_TASK_ID is not set; this mode runs inside the array tasks "
        "that agglo-study --scheduler slurm submits");
  char* end = nullptr;
  const unsigned long index = std::strtoul(task, &end, 10);
  if (*end != '\0' || index >= grid.points.size())
    throw InputError(
        fmt::format("--slurm-task: SLURM_ARRAY_TASK_ID={} is no point of this grid (0 to {})", task,
                    grid.points.size() - 1));
  const Point& p = grid.points[index];
  const fs::path run = options.runs_dir / p.name;
  const std::string job = env_or("SLURM_ARRAY_JOB_ID", env_or("SLURM_JOB_ID", "?"));
  const std::string log =
      fmt::format("slurm/logs/{}_{}_{}.log", env_or("SLURM_JOB_NAME", "agglo-points"), job, index);
  json record = {{"point", p.name}, {"job", job}, {"task", index}, {"slurm_log", log}};
  const auto write_record = [&](const char* state) {
    record["state"] = state;
    write_text(run / kTaskRecord, record.dump(2) + "\n");
  };
  fs::create_directories(run);
  // Written first: a task killed before it ends (time limit, node failure) leaves "running".
  write_record("running");

  if (std::string why = ready_point(options.runs_dir, p,
                                    grid.points[stage_sources(grid, options.runs_dir)[p.index]]);
      !why.empty()) {
    record["exit_code"] = nullptr;
    record["message"] = why;
    write_record("not_run");
    fmt::print("agglo-study: {} {}\n", p.name, why);
    return 1;
  }
  const std::uintmax_t offset = prepare_point(run, config, p);
  const pid_t pid = spawn_agglo_run(options.agglo_run, run, p, options.threads_per_job);
  g_child = pid;
  // The signals Slurm sends before a time limit or a scancel reach agglo-run, which checkpoints.
  std::signal(SIGTERM, forward_to_child);
  std::signal(SIGINT, forward_to_child);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  g_child = 0;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const bool summary = fs::exists(run / p.summary_file());
  record["exit_code"] = code;
  if (code != 0) {
    record["message"] = fmt::format("exit {}: {}", code, failure_line(run / kRunLog, offset));
  } else if (!summary) {
    record["message"] = "agglo-run ended without " + p.summary_file();
  }
  write_record("ended");
  if (record.contains("message"))
    fmt::print("agglo-study: {} FAILED ({}); log: {}\n", p.name,
               record["message"].get<std::string>(), (run / kRunLog).string());
  else
    fmt::print("agglo-study: {} done\n", p.name);
  return code != 0 ? code : summary ? 0 : 1;
}

std::optional<TaskFailure> slurm_task_failure(const fs::path& study_dir, const Point& p) {
  const json record = read_json(study_dir / "runs" / p.name / kTaskRecord);
  std::string last_job;
  const json submissions = read_json(study_dir / "slurm" / kSubmissions);
  if (submissions.is_array() && !submissions.empty()) {
    const json& last = submissions.back();
    for (const auto& [list, job] : {std::pair{"stages", "stages_job"}, {"points", "points_job"}})
      if (last.contains(list) && last.contains(job))
        for (const json& i : last[list])
          if (i == p.index) last_job = last[job].get<std::string>();
  }
  const bool from_last = record.is_object() && record.value("job", "") == last_job;
  if (!from_last) {
    if (last_job.empty()) return std::nullopt;
    return TaskFailure{std::nullopt,
                       fmt::format("its Slurm task (job {}, task {}) left no record: it did not "
                                   "start (cancelled, or its dependency failed)",
                                   last_job, p.index)};
  }
  const std::string where = fmt::format("Slurm job {} task {}, log {}", record.value("job", "?"),
                                        p.index, record.value("slurm_log", "?"));
  const std::string state = record.value("state", "");
  if (state == "running")
    return TaskFailure{std::nullopt,
                       fmt::format("its Slurm task ended before it could record an exit code "
                                   "(time limit, scancel or a node failure?); {}",
                                   where)};
  TaskFailure f;
  if (record.contains("exit_code") && record["exit_code"].is_number_integer())
    f.exit_code = record["exit_code"].get<int>();
  f.message = fmt::format("{} ({})", record.value("message", "no " + p.summary_file()), where);
  return f;
}

}  // namespace agglo::study
