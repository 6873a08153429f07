#pragma once
// Dense scenes for the benchmarks: spheres on a jittered cubic lattice whose largest neighbours
// overlap slightly, so most pairs are in contact, as in a packed granule. (A packing made by
// agglo-pack replaces this once it exists.)
#include <cmath>

#include "agglo/cells.hpp"
#include "agglo/lattice.hpp"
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
// for a granule of about `particles` spheres of 10 µm.
inline ParticleStore fcc_granule(int particles) {
  const double radius = 5e-6, overlap = 0.0005;
  const double a = 2.0 * radius * (1.0 - overlap) * std::sqrt(2.0);
  // Four spheres a cube of edge a: the ball's radius for the requested count.
  const double ball = std::cbrt(3.0 * particles * a * a * a / 4.0 / (4.0 * 3.14159265358979));
  ParticleStore p = fcc_ball(ball, radius, overlap, 2600.0);
  p.permute(cell_order(p, 2 * radius));
  return p;
}

}  // namespace agglo::bench
