// Google Benchmark suite of the engine: pair-list build, the force phase dry and wet, the liquid
// update, the integration alone and a full step dry and wet, on agglo-pack's dense packings
// (scenes.hpp) of 1000 to 100 000 particles at size ratios 1 and 5, for 1..N threads.
//   build/release/bench/agglo-bench --benchmark_counters_tabular=true
// Arguments: {particles, size ratio, threads}. Counters: "particle_steps/s" (particles x calls
// per second of wall time), "pairs/particle" (listed pairs), "bytes/particle" (the rise of peak
// resident memory while the case built its scene and ran, over its particle count).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "agglo/engine/stepper.hpp"
#include "peak_memory.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

int particles(const benchmark::State& s) {
  return static_cast<int>(s.range(0));
}
int size_ratio(const benchmark::State& s) {
  return static_cast<int>(s.range(1));
}
void use_threads(const benchmark::State& s) {
  omp_set_num_threads(static_cast<int>(s.range(2)));
}

void report(benchmark::State& state, const Simulation& sim, const bench::PeakMemory& memory) {
  const double n = static_cast<double>(sim.particles().size());
  state.counters["particle_steps/s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["pairs/particle"] = static_cast<double>(sim.pairs().size()) / n;
  state.counters["bytes/particle"] = memory.rise_bytes() / n;
}

void BM_PairListBuild(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::packed_simulation(particles(state), size_ratio(state));
  PairList list;
  for (auto _ : state) {
    list.build(sim.particles(), 0.0, Simulation::default_skin(sim.particles()));
    benchmark::DoNotOptimize(list.first.data());
  }
  report(state, sim, memory);
}

void BM_ForcePhase(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::packed_simulation(particles(state), size_ratio(state));
  for (auto _ : state) {
    sim.prime_forces();
    benchmark::DoNotOptimize(sim.particles().fx.data());
  }
  report(state, sim, memory);
}

void BM_WetForcePhase(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::wet_simulation(particles(state), size_ratio(state), LiquidMode::uniform);
  for (auto _ : state) {
    sim.prime_forces();
    benchmark::DoNotOptimize(sim.particles().fx.data());
  }
  report(state, sim, memory);
}

// The integration alone: the same particles spread so far apart that no pair is listed, so a step
// is the two half kicks, the drift and an empty force phase.
void BM_Integration(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  ParticleStore p = bench::packed_scene(particles(state), size_ratio(state));
  for (std::size_t i = 0; i < p.size(); ++i)
    p.set_position(i, 10.0 * p.position(i));
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), bench::bench_contact(), 2e-11, skin);
  for (auto _ : state)
    sim.step();
  report(state, sim, memory);
}

void BM_FullStep(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::packed_simulation(particles(state), size_ratio(state));
  for (auto _ : state)
    sim.step();
  report(state, sim, memory);
}

// A full step of the same scene wet: capillary forces and the uniform liquid rule every step.
void BM_WetStep(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::wet_simulation(particles(state), size_ratio(state), LiquidMode::uniform);
  for (auto _ : state)
    sim.step();
  report(state, sim, memory);
}

void BM_LiquidUpdateUniform(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::wet_simulation(particles(state), size_ratio(state), LiquidMode::uniform);
  for (auto _ : state)
    sim.update_liquid();
  report(state, sim, memory);
}

void BM_LiquidUpdateLocal(benchmark::State& state) {
  use_threads(state);
  const bench::PeakMemory memory;
  Simulation sim = bench::wet_simulation(particles(state), size_ratio(state), LiquidMode::local);
  for (auto _ : state)
    sim.update_liquid();
  report(state, sim, memory);
}

// 1, 2, 4, ... below the core count, and the core count itself (bench/scaling reads them all).
std::vector<int> thread_counts() {
  const int cores = omp_get_num_procs();
  std::vector<int> counts;
  for (int t = 1; t < cores; t *= 2)
    counts.push_back(t);
  counts.push_back(cores);
  return counts;
}

void scenes(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 5000, 20000, 100000})
    for (int ratio : {1, 5})
      for (int t : thread_counts())
        b->Args({n, ratio, t});
  b->ArgNames({"particles", "size_ratio", "threads"})->UseRealTime();
}

BENCHMARK(BM_PairListBuild)->Apply(scenes);
BENCHMARK(BM_ForcePhase)->Apply(scenes);
BENCHMARK(BM_WetForcePhase)->Apply(scenes);
BENCHMARK(BM_Integration)->Apply(scenes);
BENCHMARK(BM_FullStep)->Apply(scenes);
BENCHMARK(BM_WetStep)->Apply(scenes);
BENCHMARK(BM_LiquidUpdateUniform)->Apply(scenes);
BENCHMARK(BM_LiquidUpdateLocal)->Apply(scenes);

}  // namespace
}  // namespace agglo

BENCHMARK_MAIN();
