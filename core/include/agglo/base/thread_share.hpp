#pragma once
// Each thread of a parallel region its own contiguous share of a range, the same share in every
// loop of the step that splits the same range: a loop that only touches particle i after another
// loop touched particle i needs no barrier between them, because the same thread ran both.
// OpenMP's schedule(static) gives no such promise across different loop bodies in every case
// (the loops' counts must match and nothing may sit between), so the split is made here, once.
#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace agglo {

struct IndexRange {
  std::size_t begin = 0, end = 0;
};

// The calling thread's share of [0, n): thread t of T takes [t n / T, (t + 1) n / T). Outside a
// parallel region, or on one thread, the whole range.
inline IndexRange thread_share(std::size_t n) {
#ifdef _OPENMP
  const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
  const std::size_t threads = static_cast<std::size_t>(omp_get_num_threads());
#else
  const std::size_t t = 0, threads = 1;
#endif
  return {t * n / threads, (t + 1) * n / threads};
}

}  // namespace agglo
