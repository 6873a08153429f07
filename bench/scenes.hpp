#pragma once
// Dense scenes for the benchmarks: spheres on a jittered cubic lattice whose largest neighbours
// overlap slightly, so most pairs are in contact, as in a packed granule. (A packing made by
// agglo-pack replaces this once it exists.)
#include <cmath>

#include "agglo/cells.hpp"
#include "agglo/particles.hpp"
#include "agglo/random.hpp"
#include "agglo/size_distribution.hpp"

namespace agglo::bench {

inline ParticleStore dense_scene(int particles, double size_ratio, std::uint64_t seed = 1) {
  const double d_max = 10e-6, d_min = d_max / size_ratio;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(particles))));
  const double pitch = 0.99 * d_max;
  Random rng(seed);
  ParticleStore p;
  p.reserve(particles);
  for (int k = 0; k < particles; ++k) {
    const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
    const double d = diameter_from_uniform(rng.uniform(), d_min, d_max);
    const double j = 0.02 * d_min;
    p.add(k,
          {pitch * ix + j * rng.uniform(-1, 1), pitch * iy + j * rng.uniform(-1, 1),
           pitch * iz + j * rng.uniform(-1, 1)},
          0.5 * d, 2600.0);
    p.set_velocity(
        k, {0.05 * rng.uniform(-1, 1), 0.05 * rng.uniform(-1, 1), 0.05 * rng.uniform(-1, 1)});
  }
  p.permute(cell_order(p, d_max));
  return p;
}

// A dense ball of equal spheres on an fcc lattice, nearest neighbours just touching: a stand-in
// for a granule of `particles` spheres of 10 µm.
inline ParticleStore fcc_granule(int particles) {
  const double radius = 5e-6, a = 2.0 * radius * std::sqrt(2.0) * 0.9995;
  const double ball = std::cbrt(3.0 * particles * a * a * a / 4.0 / (4.0 * 3.14159265358979));
  const int cells = static_cast<int>(std::ceil(ball / a)) + 1;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  ParticleStore p;
  std::int64_t id = 0;
  for (int i = -cells; i <= cells; ++i)
    for (int j = -cells; j <= cells; ++j)
      for (int k = -cells; k <= cells; ++k)
        for (const auto& b : basis) {
          const Vec3 x{a * (i + b[0]), a * (j + b[1]), a * (k + b[2])};
          if (norm(x) <= ball) p.add(id++, x, radius, 2600.0);
        }
  p.permute(cell_order(p, 2 * radius));
  return p;
}

}  // namespace agglo::bench
