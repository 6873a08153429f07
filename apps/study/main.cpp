// agglo-study: the paper's parameter study (docs/model.md#studies) in one command.
//   agglo-study --config data/presets/quick.toml --out DIR
// Runs the grid [study] friction x size_ratio x samples (x study.liquid amounts x study.variants:
// grid.hpp), each point an agglo-run into
// DIR/runs/sr<size ratio>/s<sample>/mu<friction>/ (one packing and granule per size ratio and
// sample, shared by every friction), study.jobs points at once with study.threads_per_job
// threads each (by default from the machine: share.hpp); then writes DIR/study.csv (every run),
// DIR/study.json (mean, std and count per grid point, the trends), the pictures of Fig. 3-5 with
// their data and gnuplot scripts, and DIR/report.md. With study.impact_velocity or
// study.impact_angle each point is an impact instead, and the results are impacts.hpp's. Finished
// points are not run again, so an interrupted study resumes where it stopped; a failed point is
// reported and the others go on. With --scheduler slurm the grid goes to Slurm instead, as job
// arrays with the aggregation as a dependent job (slurm.hpp); --resume then submits only the
// points still missing.
// Exit: 0 all done; 1 a point failed or a picture could not be made (tables and report are
// still written); 2 bad input (nothing run); 130/143 interrupted (running points checkpoint).
#include <omp.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/setup/convergence_checks.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "cli.hpp"
#include "convergence.hpp"
#include "estimate.hpp"
#include "figures.hpp"
#include "folder_lock.hpp"
#include "grid.hpp"
#include "impacts.hpp"
#include "report.hpp"
#include "runner.hpp"
#include "share.hpp"
#include "slurm.hpp"
#include "tables.hpp"
#include "trends.hpp"

using namespace agglo;
using namespace agglo::study;
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path.string(), [&](std::ostream& s) { s << text; });
}

struct StudyResults {
  std::vector<Trend> trends;
  std::string figure_problem;
  bool drawn_any = false;
};

// study.csv, study.json, the figures and report.md of one grid into `out`.
StudyResults write_results(const fs::path& out, const Config& config, const Grid& grid,
                           const std::vector<RunRecord>& runs,
                           const std::vector<FailedPoint>& failed, const std::string& gnuplot) {
  const std::vector<GridPoint> points = aggregate(grid, runs);
  StudyResults result;
  result.trends = check_trends(grid, points, runs);
  write_text(out / "study.csv", study_csv(runs));
  const FigureResult figures = make_figures(out, grid, points, runs, gnuplot);
  std::vector<std::string> failed_names;
  for (const FailedPoint& f : failed)
    failed_names.push_back(f.name);
  nlohmann::json summary = study_json(grid, points, failed_names, to_json(result.trends));
  nlohmann::json conventions = nlohmann::json::array();
  for (const TrendFields& f : convention_fields())
    conventions.push_back({{"stress_ratio", f.stress_ratio},
                           {"wet_coordination", f.wet_coordination},
                           {"trends", to_json(check_convention_trends(grid, points, f))}});
  summary["trends_under_each_convention"] = std::move(conventions);
  nlohmann::json drawn = nlohmann::json::array();
  for (const Figure& f : figures.figures)
    if (f.drawn) drawn.push_back(f.name + ".png");
  result.drawn_any = !drawn.empty();
  summary["figures"] = {{"drawn", drawn}, {"problem", figures.problem}};
  summary["failures"] = failures_json(failed);
  write_text(out / "study.json", summary.dump(2) + "\n");
  write_text(out / "report.md",
             report_markdown({&config, &grid, &points, &runs, &failed, &result.trends, &figures}));
  result.figure_problem = figures.problem;
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-study: the paper's parameter study (friction x size ratio x samples, or impacts, "
      "docs/model.md#studies), its tables, figures and report"};
  app::CommonOptions common;
  common.out_dir = "out/study";
  app::add_common_options(cli, common);
  std::string gnuplot = "gnuplot";
  bool report_only = false;
  cli.add_option("--gnuplot", gnuplot,
                 "gnuplot program that draws the figures (a name looked up on PATH, or a path); "
                 "\"none\" writes the figures' data and scripts only (default: gnuplot)")
      ->type_name("PROGRAM");
  cli.add_flag("--report-only", report_only,
               "run no point: rebuild study.csv, study.json, the figures and report.md from the "
               "runs already finished in --out (default: off)");
  std::string scheduler = "local";
  bool dry_run = false, resume = false, slurm_task = false;
  cli.add_option("--scheduler", scheduler,
                 "where the points run: \"local\" (study.jobs at once on this machine) or "
                 "\"slurm\" (submitted as job arrays with sbatch, options from [slurm]; the "
                 "aggregation runs as a job after them) (default: local)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->type_name("NAME");
  cli.add_flag("--dry-run", dry_run,
               "with --scheduler slurm: write the sbatch scripts into DIR/slurm/ and print the "
               "commands, submit nothing (default: off)");
  cli.add_flag(
      "--resume", resume,
      "with --scheduler slurm: submit again only the points without a finished "
      "compression (or impact), in a folder submitted before (the local scheduler always resumes) "
      "(default: off)");
  bool estimate = false;
  cli.add_flag("--estimate", estimate,
               "run no point: print each stage's steps, particle-steps and expected wall time on "
               "this machine (timed by a short run of the engine), then exit (default: off)");
  cli.add_flag("--slurm-task", slurm_task,
               "run the grid point SLURM_ARRAY_TASK_ID and record how it ended; used by the "
               "array tasks that --scheduler slurm submits (default: off)");
  cli.footer(
      "--threads N sets the threads of each point (wins over study.threads_per_job); --seed N "
      "is the study's base seed, from which each (size ratio, sample) draws its own.");
  return app::run_app("study", argc, argv, cli, [&]() -> int {
    const Config config = app::resolve_config(common);
    const Grid grid = make_grid(config);
    // Every size ratio of the grid, before any point runs (a point's own agglo-run checks again).
    check_granule_fits(static_cast<std::size_t>(config.granule.particles),
                       static_cast<std::size_t>(config.pack.particles), config.particles.d_max,
                       grid.size_ratios);
    check_slurm_config(config.slurm);
    const bool slurm = scheduler == "slurm";
    // The points at once and their threads: as configured, or from this machine (a Slurm task
    // takes one CPU unless told). Each point at its largest stage for the memory.
    const double point_memory =
        std::max(memory_estimate(static_cast<std::size_t>(config.pack.particles), false),
                 memory_estimate(static_cast<std::size_t>(config.granule.particles), true));
    // The cores this process may use: OMP_NUM_THREADS where set (a batch job's share, or a test
    // runner's), else every core of the machine.
    const unsigned cores = static_cast<unsigned>(std::max(1, omp_get_max_threads()));
    const int asked_threads = !common.threads        ? config.study.threads_per_job
                              : *common.threads == 0 ? static_cast<int>(std::max(1u, cores))
                                                     : *common.threads;
    // The points still to run share the machine (a resumed study's last point gets every core); a
    // Slurm submission, a Slurm task and a report run one point at a time here, if any.
    std::size_t to_run = 0;
    for (const Point& p : grid.points)
      to_run += !fs::exists(fs::path(common.out_dir) / "runs" / p.name / p.summary_file());
    MachineShare share =
        slurm || slurm_task || report_only
            ? MachineShare{1, std::max(1, asked_threads), ""}
            : machine_share(config.study.jobs, asked_threads, std::max<std::size_t>(1, to_run),
                            cores, point_memory, machine_memory().available);
    if (const unsigned machine = std::thread::hardware_concurrency();
        !share.reason.empty() && share.reason != "as configured" && cores < machine)
      share.reason += fmt::format(" (OMP_NUM_THREADS: {} of the machine's {})", cores, machine);
    if (slurm && common.threads && *common.threads == 0)
      throw InputError(
          "--threads 0: a Slurm task needs a CPU count (--cpus-per-task); give --threads N, or "
          "leave it out for study.threads_per_job (0 there: one CPU a task)");
    check_memory(share.jobs * point_memory,
                 fmt::format("study.jobs = {} points at once of pack.particles = {}", share.jobs,
                             config.pack.particles));
    // The configuration as it runs here (config.toml keeps the keys as given, 0 for "from the
    // machine", so that the folder moves to another machine as it is).
    Config here = config;
    here.study.jobs = share.jobs;
    here.study.threads_per_job = share.threads;
    if (dry_run && !slurm) throw InputError("--dry-run: only with --scheduler slurm");
    if (slurm_task && (slurm || report_only))
      throw InputError("--slurm-task: runs one point; give neither --scheduler nor --report-only");
    const int threads = share.threads;
    // The base configuration's settings outside what the convergence study showed harmless
    // (a variant's own show in its run's log), once for every size ratio of the grid.
    if (!common.quiet && !slurm_task && !report_only) {
      std::set<std::string> said;
      for (const double ratio : grid.size_ratios) {
        Config c = config;
        c.particles.size_ratio = ratio;
        for (const std::string& w : convergence_warnings(
                 c, compression_steps(c).limits, static_cast<std::size_t>(c.granule.particles)))
          if (said.insert(w).second) fmt::print(stderr, "agglo-study: warning: {}\n", w);
      }
    }
    if (estimate) {
      if (!share.reason.empty())
        fmt::print("{} point{} at once, {} thread{} each ({})\n", share.jobs,
                   share.jobs == 1 ? "" : "s", share.threads, share.threads == 1 ? "" : "s",
                   share.reason);
      fmt::print("{}", estimate_text(grid, here, threads));
      return 0;
    }
    const fs::path out = common.out_dir;
    const fs::path runs_dir = out / "runs";
    const fs::path self = fs::canonical("/proc/self/exe");
    const fs::path agglo_run = self.parent_path() / "agglo-run";
    if (!report_only && !fs::exists(agglo_run))
      throw RunError(
          fmt::format("agglo-run not found beside agglo-study ({})", agglo_run.string()));

    if (slurm_task) {
      // Many tasks share the folder at once: no folder lock, and config.toml stays as the
      // submitter wrote it (every task loaded it).
      RunnerOptions options;
      options.agglo_run = agglo_run;
      options.runs_dir = runs_dir;
      options.threads_per_job = threads;
      return run_slurm_task(grid, config, options);
    }
    const app::FolderLock lock(out, common.quiet);
    fs::create_directories(runs_dir);
    write_text(out / "config.toml", to_toml(config));

    if (slurm && !report_only) {
      SlurmSubmitOptions options;
      options.study_dir = fs::absolute(out).lexically_normal();
      options.agglo_study = self;
      options.threads = threads;
      options.gnuplot = gnuplot;
      options.dry_run = dry_run;
      if (dry_run && !common.quiet) fmt::print("{}", estimate_text(grid, here, threads));
      options.resume = resume;
      options.quiet = common.quiet;
      return submit_to_slurm(grid, config, options);
    }

    std::vector<Outcome> outcomes(grid.points.size());
    if (!report_only) {
      if (!common.quiet) {
        fmt::print(
            stderr,
            "agglo-study: {} points ({} size ratios x {} samples x {} frictions{}{}{}), {} "
            "at once, {} threads each ({}), into {}\n",
            grid.points.size(), grid.size_ratios.size(), grid.samples, grid.frictions.size(),
            grid.liquids.empty() ? "" : fmt::format(" x {} liquid amounts", grid.liquids.size()),
            grid.variants.empty() ? "" : fmt::format(" x {} variants", grid.variants.size()),
            !grid.impacts() ? ""
                            : fmt::format(" x {} impact velocities x {} angles",
                                          grid.impact_velocities.size(), grid.impact_angles.size()),
            share.jobs, threads, share.reason, runs_dir.string());
        if (cores > 0 && static_cast<unsigned>(share.jobs * threads) > cores)
          fmt::print(stderr, "agglo-study: note: {} jobs x {} threads exceed the {} cores\n",
                     share.jobs, threads, cores);
      }
      RunnerOptions options;
      options.agglo_run = agglo_run;
      options.runs_dir = runs_dir;
      options.jobs = share.jobs;
      options.threads_per_job = threads;
      options.strain_max = config.compress.strain_max;
      options.quiet = common.quiet;
      const RunnerResult result = run_points(grid, config, options);
      if (result.signal != 0) {
        if (!common.quiet)
          fmt::print(stderr,
                     "agglo-study: interrupted; the running points wrote checkpoints. Run the same "
                     "command again to resume.\n");
        return result.signal == SIGINT ? 130 : 143;
      }
      outcomes = result.outcomes;
    }

    std::vector<RunRecord> runs;
    std::vector<FailedPoint> failed;
    bool drawn_any = false;
    for (const Point& p : grid.points) {
      const Outcome& o = outcomes[p.index];
      if (!report_only && !o.finished()) {
        failed.push_back(
            {p.name, o.message,
             o.state == Outcome::State::failed || o.state == Outcome::State::interrupted
                 ? std::optional<int>(o.exit_code)
                 : std::nullopt});
        continue;
      }
      if (report_only && !fs::exists(runs_dir / p.name / p.summary_file())) {
        // Run by Slurm: its task's record says how it ended.
        if (const auto task = slurm_task_failure(out, p))
          failed.push_back({p.name, task->message, task->exit_code});
        else
          failed.push_back({p.name, "no " + p.summary_file() + " (not run or not finished)"});
        continue;
      }
      try {
        runs.push_back(read_run(runs_dir, p));
      } catch (const RunError& e) {
        failed.push_back({p.name, e.what()});
      }
    }
    std::string figure_problems;
    std::vector<Trend> trends;
    nlohmann::json convergence_rows = nlohmann::json::array();
    if (grid.impacts()) {
      const ImpactResults r = write_impact_results(out, config, grid, runs, failed, gnuplot);
      figure_problems = r.figure_problem;
      drawn_any = r.drawn;
    } else if (grid.conditions.size() == 1 && grid.conditions[0].label.empty()) {
      const StudyResults r = write_results(out, config, grid, runs, failed, gnuplot);
      trends = r.trends;
      figure_problems = r.figure_problem;
      drawn_any = r.drawn_any;
    } else {
      // One set of tables, trends, figures and report per condition (liquid amount, variant),
      // in its own folder; the top folder gets every run in study.csv and the conditions side by
      // side.
      write_text(out / "study.csv", study_csv(runs));
      nlohmann::json by_liquid = nlohmann::json::object();
      nlohmann::json by_condition = nlohmann::json::object();
      std::vector<LiquidStudy> studies;
      std::vector<ConditionStudy> conditions;
      for (std::size_t k = 0; k < grid.conditions.size(); ++k) {
        const Condition& c = grid.conditions[k];
        const Grid sub = condition_subgrid(grid, k);
        std::vector<RunRecord> sub_runs;
        for (const RunRecord& r : runs)
          if (r.point->condition_index == k) sub_runs.push_back(r);
        std::vector<FailedPoint> sub_failed;
        for (const FailedPoint& f : failed)
          if (f.name.find("/" + c.label + "/") != std::string::npos) sub_failed.push_back(f);
        const Config sub_config = condition_config(config, grid, k);
        const fs::path dir = out / c.label;
        fs::create_directories(dir);
        const StudyResults r = write_results(dir, sub_config, sub, sub_runs, sub_failed, gnuplot);
        if (!r.figure_problem.empty())
          figure_problems += (figure_problems.empty() ? "" : "\n") + r.figure_problem;
        drawn_any = drawn_any || r.drawn_any;
        for (const Trend& t : r.trends) {
          Trend named = t;
          named.claim = fmt::format("[{}] {}", c.label, t.claim);
          trends.push_back(named);
        }
        const std::vector<GridPoint> points = aggregate(sub, sub_runs);
        const std::string liquid = grid.liquids.empty() ? "" : grid.liquids[c.liquid_index];
        const std::string variant = grid.variants.empty() ? "" : grid.variants[c.variant_index];
        if (grid.variants.empty()) {
          studies.push_back({c.label, liquid, sub, points});
          by_liquid[c.label] = {{"liquid", liquid}, {"folder", c.label}};
        }
        conditions.push_back({c.label, liquid, variant, sub_config, sub, points, sub_runs});
        by_condition[c.label] = {{"liquid", liquid}, {"variant", variant}, {"folder", c.label}};
      }
      std::vector<std::string> failed_names;
      for (const FailedPoint& f : failed)
        failed_names.push_back(f.name);
      nlohmann::json summary = {{"conditions", by_condition},
                                {"points", grid.points.size()},
                                {"finished", runs.size()},
                                {"failed", failed_names}};
      if (grid.variants.empty()) {
        summary["liquid"] = by_liquid;
        write_text(out / "report.md", liquid_report_markdown(config, grid, studies, failed));
      } else {
        const ConvergenceResult c =
            write_convergence(out, config, grid, conditions, failed, gnuplot);
        summary["convergence"] = c.json;
        convergence_rows = c.json["rows"];
        if (!c.figure_problem.empty())
          figure_problems += (figure_problems.empty() ? "" : "\n") + c.figure_problem;
        drawn_any = drawn_any || c.drawn_any;
      }
      write_text(out / "study.json", summary.dump(2) + "\n");
    }

    if (!common.quiet) {
      if (!grid.variants.empty()) {
        // A convergence study: the variants' verdicts (each condition's trends are in its report).
        for (const nlohmann::json& row : convergence_rows)
          if (row["verdict"] != "base")
            fmt::print("{:<16} size ratio {}, mu {}: {}\n", row["verdict"].get<std::string>() + ":",
                       row["size_ratio"].get<double>(), row["friction"].get<double>(),
                       row["condition"].get<std::string>());
      } else {
        for (const Trend& t : trends)
          fmt::print("{:<14} {}\n", to_string(t.verdict) + ":", t.claim);
      }
      fmt::print("results in {}/ (study.csv, study.json, report.md{})\n", out.string(),
                 !drawn_any       ? ""
                 : grid.impacts() ? ", impact_regime.png"
                 : grid.conditions.size() == 1 && grid.conditions[0].label.empty()
                     ? ", fig*.png"
                     : ", one folder of figures a condition");
    }
    std::string problems;
    if (!failed.empty()) {
      problems =
          fmt::format("{} of {} points failed or did not run:", failed.size(), grid.points.size());
      for (const FailedPoint& f : failed)
        problems += fmt::format("\n  {}: {}", f.name, f.message);
    }
    if (!figure_problems.empty()) problems += (problems.empty() ? "" : "\n") + figure_problems;
    if (!problems.empty())
      throw RunError(problems + "\n(study.csv, study.json and report.md hold the rest)");
    return 0;
  });
}
