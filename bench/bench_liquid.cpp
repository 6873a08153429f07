// The liquid update against the full step of a wet granule (issue: the update must cost at most
// 15 % of a step at 2 threads with update_every = 1). Arguments: {particles, threads}.
#include <benchmark/benchmark.h>
#include <omp.h>

#include "agglo/stepper.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

Simulation wet_granule(const benchmark::State& state, LiquidMode mode) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  ParticleStore p = bench::fcc_granule(static_cast<int>(state.range(0)));
  ContactParams c;
  c.friction = 0.4;
  c.kappa = 0.45;
  const double skin = Simulation::default_skin(p);
  const double total = liquid_volume(p, 0.018);
  Simulation sim(std::move(p), c, 1e-9, skin);
  LiquidParams lp;
  lp.mode = mode;
  lp.total_volume = total;
  sim.activate_liquid(lp);
  sim.run(10);
  return sim;
}

void rate(benchmark::State& state, const Simulation& sim) {
  state.counters["particle_steps/s"] = benchmark::Counter(
      static_cast<double>(sim.particles().size()) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
  state.counters["bonds/particle"] = static_cast<double>(sim.liquid()->counters(sim).bonds) /
                                     static_cast<double>(sim.particles().size());
}

void BM_WetStep(benchmark::State& state) {
  Simulation sim = wet_granule(state, LiquidMode::uniform);
  for (auto _ : state)
    sim.step();
  rate(state, sim);
}

void BM_LiquidUpdateUniform(benchmark::State& state) {
  Simulation sim = wet_granule(state, LiquidMode::uniform);
  for (auto _ : state)
    sim.liquid()->after_forces(sim);
  rate(state, sim);
}

void BM_LiquidUpdateLocal(benchmark::State& state) {
  Simulation sim = wet_granule(state, LiquidMode::local);
  for (auto _ : state)
    sim.liquid()->after_forces(sim);
  rate(state, sim);
}

void granules(benchmark::internal::Benchmark* b) {
  for (int n : {1000, 5000, 20000})
    for (int t = 1; t <= omp_get_num_procs(); t *= 2)
      b->Args({n, t});
  b->ArgNames({"particles", "threads"})->UseRealTime();
}

BENCHMARK(BM_WetStep)->Apply(granules);
BENCHMARK(BM_LiquidUpdateUniform)->Apply(granules);
BENCHMARK(BM_LiquidUpdateLocal)->Apply(granules);

}  // namespace
}  // namespace agglo
