#pragma once
// Runs the points of a study as agglo-run subprocesses, study.jobs at a time.
//
// Sharing a packing: one point of each (size ratio, sample) group, its source (stage_sources():
// the group's first friction, its leader, unless the leader's records hold no stages) runs
// agglo-run in full; every other point of the group waits for it, then gets a copy of the
// source's pack/ and granule/ folders (with their inputs.toml) before its own agglo-run, whose
// reuse rule then takes them instead of packing again. Copies rather than links or a shared
// folder: agglo-run stays unchanged and each run folder stays complete on its own (it can be
// moved, archived or rerun alone); the files are small next to a compression (about 100 bytes a
// particle). A follower's stage is left alone when its inputs.toml already equals the source's,
// so a finished study is not touched by a rerun.
//
// Each agglo-run writes its output to <run>/agglo-run.log (appended), so the terminal shows only
// the study's progress line and one line per finished or failed point.
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "grid.hpp"

namespace agglo::study {

struct Outcome {
  enum class State { pending, running, ran, already_done, failed, not_run, interrupted };
  State state = State::pending;
  int exit_code = 0;
  double seconds = 0;   // wall time of its agglo-run in this invocation
  std::string message;  // why it failed or was not run
  bool finished() const { return state == State::ran || state == State::already_done; }
};

struct RunnerOptions {
  std::filesystem::path agglo_run;  // the executable
  std::filesystem::path runs_dir;   // DIR/runs
  int jobs = 1;
  int threads_per_job = 1;
  double strain_max = 0.3;  // for the progress of running compressions
  bool quiet = false;
};

struct RunnerResult {
  std::vector<Outcome> outcomes;  // one per grid point
  int signal = 0;                 // SIGINT/SIGTERM received (then forwarded), 0 if none
};

// Runs every point; never throws for a point that fails (its Outcome says why). Installs its own
// SIGINT/SIGTERM handlers: on a signal no new point starts, the signal is forwarded to every
// running agglo-run (which checkpoints), and run_points returns once they have all ended.
RunnerResult run_points(const Grid& grid, const Config& config, const RunnerOptions& options);

// The name of a run folder's files the study writes or reads.
inline constexpr const char* kPointConfig = "study_point.toml";
inline constexpr const char* kRunLog = "agglo-run.log";

// The steps of one point, shared by the local runner and the Slurm tasks (slurm.hpp), so a point
// runs the same way under either scheduler.

// A stage folder that agglo-run has completed holds its inputs.toml (written last).
bool has_stages(const std::filesystem::path& run);

// Gives `follower` the leader's pack/ and granule/ unless it already has the same ones.
void share_stages(const std::filesystem::path& leader, const std::filesystem::path& follower);

// For each point, the index of the point whose packing and granule it takes (its own index where
// it makes them): its group's leader; but where the leader finished without them (its records
// copied from elsewhere by scripts/study-records, which keep no stages), the group's first point
// that has them, else its first point not yet finished that can make them (not a point of a
// variant, which compresses the base's granule: agglo-run --keep-granule). So a group resumed
// into a copy of the records packs once, not once for every friction still to run. A point
// counts as finished here when its summary is there.
std::vector<std::size_t> stage_sources(const Grid& grid, const std::filesystem::path& runs_dir);

// Makes the point's folder and gives it the packing and granule of `source` (its entry of
// stage_sources) unless it is its own source: the source's stages, else the ones it already has,
// else none where the source finished without them, so that agglo-run makes them; returns why
// the point cannot run (its group's stages failed), empty if it can.
std::string ready_point(const std::filesystem::path& runs_dir, const Point& point,
                        const Point& source);

// Whether the point finished under this configuration: its summary.json is there and its
// study_point.toml holds the configuration the study gives it now (threads, scheduling and Slurm
// settings aside). Such a point is not run again; this holds too for a point's records copied
// from elsewhere (scripts/study-records), which keep no stages for agglo-run to recognise.
bool finished_as_configured(const std::filesystem::path& run, const Config& config, const Point& p);
// Writes <run>/study_point.toml and a header line in <run>/agglo-run.log; returns the log's size
// after the header, from where failure_line() reads this run's messages.
std::uintmax_t prepare_point(const std::filesystem::path& run, const Config& config,
                             const Point& point);

// Starts agglo-run for the point in `run` with its output appended to <run>/agglo-run.log
// (with --keep-granule for a point of a variant).
pid_t spawn_agglo_run(const std::filesystem::path& agglo_run, const std::filesystem::path& run,
                      const Point& point, int threads);

// The last "error:" line agglo-run and its stages wrote since `offset`, else the last line.
std::string failure_line(const std::filesystem::path& log, std::uintmax_t offset);

}  // namespace agglo::study
