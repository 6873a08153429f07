// Google Benchmark suite of the engine core: pair-list build, the force phase, and a full step on
// dense scenes, for 1..N threads. Run: build/release/bench/agglo-bench
// --benchmark_counters_tabular=true Arguments: {particles, size ratio, threads}. Counter
// "particle_steps/s": particles x steps per second of wall time.
#include <benchmark/benchmark.h>
#include <omp.h>

#include "agglo/forces.hpp"
#include "agglo/stepper.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

ContactParams bench_contact() {
  ContactParams c;
  c.friction = 0.5;
  c.damping = DampingMode::capped;
  return c;
}

Simulation make_sim(const benchmark::State& state) {
  omp_set_num_threads(static_cast<int>(state.range(2)));
  ParticleStore p =
      bench::dense_scene(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const double skin = Simulation::default_skin(p);
  return Simulation(std::move(p), bench_contact(), 2e-11, skin);
}

void report(benchmark::State& state, const Simulation& sim) {
  state.counters["particle_steps/s"] = benchmark::Counter(
      static_cast<double>(sim.particles().size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["pairs/particle"] =
      static_cast<double>(sim.pairs().size()) / static_cast<double>(sim.particles().size());
}

void BM_PairListBuild(benchmark::State& state) {
  Simulation sim = make_sim(state);
  PairList list;
  for (auto _ : state) {
    list.build(sim.particles(), 0.0, Simulation::default_skin(sim.particles()));
    benchmark::DoNotOptimize(list.first.data());
  }
  report(state, sim);
}

void BM_ForcePhase(benchmark::State& state) {
  Simulation sim = make_sim(state);
  for (auto _ : state) {
    sim.prime_forces();
    benchmark::DoNotOptimize(sim.particles().fx.data());
  }
  report(state, sim);
}

void BM_FullStep(benchmark::State& state) {
  Simulation sim = make_sim(state);
  for (auto _ : state)
    sim.step();
  report(state, sim);
}

void scenes(benchmark::internal::Benchmark* b) {
  const int max_threads = omp_get_num_procs();
  for (int n : {1000, 5000, 20000, 100000})
    // Size ratio 1 only until agglo-pack makes the polydisperse packings: a lattice cannot pack
    // ratio 5 densely.
    for (int t = 1; t <= max_threads; t *= 2)
      b->Args({n, 1, t});
  b->ArgNames({"particles", "size_ratio", "threads"})->UseRealTime();
}

BENCHMARK(BM_PairListBuild)->Apply(scenes);
BENCHMARK(BM_ForcePhase)->Apply(scenes);
BENCHMARK(BM_FullStep)->Apply(scenes);

}  // namespace
}  // namespace agglo

BENCHMARK_MAIN();
