#include "share.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace agglo::study {

MachineShare machine_share(int jobs, int threads, std::size_t points, unsigned cores,
                           double point_memory, double available_memory) {
  MachineShare share;
  const int n_cores = static_cast<int>(std::max(1u, cores));
  const int n_points = static_cast<int>(std::clamp<std::size_t>(points, 1, 1u << 20));
  // Points whose memory fits at once (at least one: check_memory refuses what does not fit).
  int fit = n_points;
  if (available_memory > 0 && point_memory > 0)
    fit = static_cast<int>(std::clamp(std::floor(available_memory / point_memory), 1.0,
                                      static_cast<double>(n_points)));
  share.jobs =
      jobs > 0 ? jobs : std::max(1, std::min({n_cores / std::max(1, threads), n_points, fit}));
  share.threads = threads > 0 ? threads : std::max(1, n_cores / share.jobs);
  if (jobs > 0 && threads > 0) {
    share.reason = "as configured";
    return share;
  }
  std::string limit;
  if (jobs <= 0 && share.jobs == fit && fit < n_cores && fit < n_points)
    limit = fmt::format(", and memory for {} at once", fit);
  share.reason =
      fmt::format("{} from the machine: {} core{}, {} point{} to run{}",
                  jobs <= 0 && threads <= 0 ? "study.jobs and study.threads_per_job"
                  : jobs <= 0               ? "study.jobs"
                                            : "study.threads_per_job",
                  n_cores, n_cores == 1 ? "" : "s", n_points, n_points == 1 ? "" : "s", limit);
  return share;
}

}  // namespace agglo::study
