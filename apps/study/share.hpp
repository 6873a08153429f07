#pragma once
// How a study shares the machine among its points: study.jobs points at once with
// study.threads_per_job threads each, where the configuration (or --threads) says; where it says
// 0, the default, from the machine. Results are the same bits for any thread count, so the choice
// changes only the wall time.
#include <cstddef>
#include <optional>
#include <string>

namespace agglo::study {

struct MachineShare {
  int jobs = 1;     // points at once
  int threads = 1;  // threads of each point
  // What was chosen and why, one line for the user ("2 points at once, 1 thread each: ...").
  std::string reason;
};

// `points`: those still to run. `jobs`, `threads`: study.jobs and the threads asked for (--threads,
// else study.threads_per_job), 0 for "from the machine". Chosen: one thread a point, as many points
// at once as there are cores, points and memory for them (a point scales below linearly with
// threads, so separate points use the cores best); the cores left to each point are its threads.
// `cores`: those the study may use (omp_get_max_threads(): OMP_NUM_THREADS where set);
// `point_memory`, `available_memory`: bytes (0 available: unknown, no limit).
MachineShare machine_share(int jobs, int threads, std::size_t points, unsigned cores,
                           double point_memory, double available_memory);

}  // namespace agglo::study
