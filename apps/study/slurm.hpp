#pragma once
// agglo-study on a cluster: the grid submitted to Slurm as job arrays, the aggregation as a job
// that depends on them.
//
// What is submitted (scripts in DIR/slurm/, logs in DIR/slurm/logs/):
//   stages.sbatch     an array with one task per (size ratio, sample) group whose packing and
//                     granule are not made yet: the point that makes them (its source,
//                     runner.hpp's stage_sources(): the group's first friction, its leader,
//                     unless the leader's records hold no stages) run in full by agglo-run, as
//                     the local scheduler runs it first;
//   points.sbatch     an array with one task per other point still to run, after the stages
//                     array (afterany);
//   aggregate.sbatch  agglo-study --report-only (study.csv, study.json, figures, report.md),
//                     after both arrays (afterany), so it also reports the points that failed.
// An array task's SLURM_ARRAY_TASK_ID is its point's index in the grid (DIR/slurm/points.tsv).
//
// Why a first array rather than a lock: the points of a group copy their source's pack/ and
// granule/ (runner.hpp), so they must not start before the source has made them. A lock would
// hold a whole allocation idle while its point waits for another task's packing, and would need
// a file system whose locks work across nodes (NFS often does not); a dependency costs nothing
// while it waits and needs nothing of the file system. The dependency is afterany, not afterok:
// a dependency is on the whole array, so with afterok one group's failed packing would cancel
// every point of every group. With afterany each point checks its own group's stages and, if
// they failed, ends as "not run", exactly as under the local scheduler.
//
// Each task records how it ended in runs/<point>/slurm_task.json (its job, task, exit code and
// the error line of its agglo-run.log); the aggregation reports the failed points from these.
// `--resume` submits only the points without their last stage's summary.json
// (Point::summary_file()), once nothing of the previous submission is still queued or running.
#include <filesystem>
#include <optional>
#include <string>

#include "grid.hpp"
#include "runner.hpp"

namespace agglo::study {

// Checks the [slurm] keys; throws InputError naming the key (slurm.partition, slurm.account,
// slurm.time_limit, slurm.extra[i]).
void check_slurm_config(const SlurmConfig& slurm);

struct SlurmSubmitOptions {
  std::filesystem::path study_dir;    // absolute
  std::filesystem::path agglo_study;  // this executable, absolute
  int threads = 1;                    // --cpus-per-task and agglo-run --threads
  std::string gnuplot = "gnuplot";    // for the aggregation job
  bool dry_run = false;               // write the scripts, submit nothing
  bool resume = false;                // a folder that was submitted before: submit what is missing
  bool quiet = false;
};

// Writes the scripts and submits them (unless dry_run); prints the job ids. Returns the exit
// code of agglo-study. Throws InputError or RunError with a message a user can act on.
int submit_to_slurm(const Grid& grid, const Config& config, const SlurmSubmitOptions& options);

// Inside an array task: runs the grid point SLURM_ARRAY_TASK_ID and records how it ended.
// Returns the task's exit code (agglo-run's; 1 for a point that could not run).
int run_slurm_task(const Grid& grid, const Config& config, const RunnerOptions& options);

// For a point without its summary.json (Point::summary_file()): what its Slurm task recorded (or
// why it recorded nothing), and its exit code if it had one; nullopt when the point was never
// submitted to Slurm (then the caller's own message stands).
struct TaskFailure {
  std::optional<int> exit_code;
  std::string message;
};
std::optional<TaskFailure> slurm_task_failure(const std::filesystem::path& study_dir,
                                              const Point& point);

inline constexpr const char* kTaskRecord = "slurm_task.json";

}  // namespace agglo::study
