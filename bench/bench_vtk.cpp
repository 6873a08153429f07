// One VTK frame (particles, contacts, platens and the three collections) of a dense granule,
// against its budget: at most the time of 200 steps. Counter "frame/200 steps": a frame's
// wall time over that of 200 full steps of the same scene, measured just before (must stay <= 1).
//   build/release/bench/agglo-bench --benchmark_filter=WriteFrame
#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/box.hpp"
#include "agglo/io/vtk_writer.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

void BM_WriteFrame(benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(2)));
  Simulation sim =
      bench::packed_simulation(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PlanarWall bottom, top;
  bottom.normal = {0, 0, 1};
  top.normal = {0, 0, -1};
  // The platens on the scene's lowest and highest surfaces, as agglo-compress places them.
  const Box extent = bounding_box(sim.particles());
  bottom.point = {0, 0, extent.lo.z};
  top.point = {0, 0, extent.hi.z};
  sim.add_wall(bottom);
  sim.add_wall(top);

  using clock = std::chrono::steady_clock;
  sim.run(20);  // warm caches and the pair list
  auto t0 = clock::now();
  sim.run(200);
  const double steps200 = std::chrono::duration<double>(clock::now() - t0).count();

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("agglo_bench_vtk_" + std::to_string(::getpid()));
  io::FrameWriter frames(dir.string());
  double writing = 0;
  for (auto _ : state) {
    t0 = clock::now();
    frames.write(sim);
    writing += std::chrono::duration<double>(clock::now() - t0).count();
    state.PauseTiming();
    sim.step();  // a new time, so each frame is appended, not a replacement
    state.ResumeTiming();
  }
  std::filesystem::remove_all(dir);
  const double per_frame = writing / static_cast<double>(state.iterations());
  state.counters["frame/200 steps"] = per_frame / steps200;
  std::size_t lines = 0;
  for (std::size_t q = 0; q < sim.pairs().size(); ++q)
    lines += io::is_interacting(sim.pair_forces(), q) ? 1 : 0;
  state.counters["pairs"] = static_cast<double>(sim.pairs().size());
  state.counters["contact_lines"] = static_cast<double>(lines);
}

void frame_scenes(benchmark::internal::Benchmark* b) {
  for (int t = 1; t <= omp_get_num_procs(); t *= 2)
    b->Args({5000, 1, t});
  b->ArgNames({"particles", "size_ratio", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_WriteFrame)->Apply(frame_scenes);

}  // namespace
}  // namespace agglo
