#pragma once
// The benchmarks' scenes: dense packings made by agglo-pack (data/bench/packing-ratio-R.xyzr,
// 5000 particles at rest under the quick preset's pressure, size ratios 1 and 5), tiled side by
// side to reach larger counts and cut to a cube of exactly the count asked for, with seeded random
// velocities of +-0.05 m/s per component (the workload of bench/compare-lammps). The tiles' seams
// leave a thin layer of lower density, a few per cent of the pairs at 100 000 particles.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "agglo/base/random.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/box.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/laws/damping_laws.hpp"

#ifndef AGGLO_BENCH_DATA_DIR
#error "AGGLO_BENCH_DATA_DIR must name the folder of the benchmark packings"
#endif

namespace agglo::bench {

inline ParticleStore packed_scene(int particles, int size_ratio, std::uint64_t seed = 1) {
  const std::string path =
      fmt::format("{}/packing-ratio-{}.xyzr", AGGLO_BENCH_DATA_DIR, size_ratio);
  const ParticleStore tile = io::read_xyzr(path, 2600.0);
  const Box extent = bounding_box(tile);
  const double lo[3] = {extent.lo.x, extent.lo.y, extent.lo.z};
  const double edge[3] = {extent.size().x, extent.size().y, extent.size().z};
  const int copies = static_cast<int>(
      std::ceil(std::cbrt(static_cast<double>(particles) / static_cast<double>(tile.size()))));
  // Every copy, then the `particles` nearest the centre of the block in the max-norm: a cube.
  struct Candidate {
    double x, y, z, r, distance;
  };
  std::vector<Candidate> all;
  const double centre[3] = {lo[0] + 0.5 * copies * edge[0], lo[1] + 0.5 * copies * edge[1],
                            lo[2] + 0.5 * copies * edge[2]};
  for (int a = 0; a < copies; ++a)
    for (int b = 0; b < copies; ++b)
      for (int c = 0; c < copies; ++c)
        for (std::size_t i = 0; i < tile.size(); ++i) {
          const double x = tile.x[i] + a * edge[0], y = tile.y[i] + b * edge[1],
                       z = tile.z[i] + c * edge[2];
          const double d =
              std::max({std::abs(x - centre[0]) / edge[0], std::abs(y - centre[1]) / edge[1],
                        std::abs(z - centre[2]) / edge[2]});
          all.push_back({x, y, z, tile.radius[i], d});
        }
  if (all.size() < static_cast<std::size_t>(particles))
    throw std::logic_error("packed_scene: too few particles");
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t u, std::size_t v) { return all[u].distance < all[v].distance; });
  Random rng(seed);
  ParticleStore p;
  p.reserve(static_cast<std::size_t>(particles));
  for (int k = 0; k < particles; ++k) {
    const Candidate& s = all[order[k]];
    p.add(k, {s.x, s.y, s.z}, s.r, 2600.0);
    p.set_velocity(
        k, {0.05 * rng.uniform(-1, 1), 0.05 * rng.uniform(-1, 1), 0.05 * rng.uniform(-1, 1)});
  }
  p.permute(cell_order(p, 2.0 * p.max_radius()));
  return p;
}

// The contact law of the benchmarks: Table 1's stiffnesses and kappa, friction 0.5, capped damping.
inline ContactParams bench_contact() {
  ContactParams c;
  c.kappa = 0.45;
  c.friction = 0.5;
  c.damping_law = law_index<DampingLaws>("capped");
  return c;
}

// A simulation of the scene at a time step the stability rule accepts for both size ratios.
inline Simulation packed_simulation(int particles, int size_ratio) {
  ParticleStore p = packed_scene(particles, size_ratio);
  const double skin = Simulation::default_skin(p);
  return Simulation(std::move(p), bench_contact(), 2e-11, skin);
}

// The same scene wet: the uniform rule (docs/model.md#how-it-is-shared-out) with Table 1's liquid
// (V_L = 0.018 of the solid volume), updated every step.
inline Simulation wet_simulation(int particles, int size_ratio, LiquidMode mode) {
  Simulation sim = packed_simulation(particles, size_ratio);
  LiquidParams lp;
  lp.mode = mode;
  lp.total_volume = liquid_volume(sim.particles(), 0.018);
  sim.activate_liquid(lp);
  return sim;
}

}  // namespace agglo::bench
