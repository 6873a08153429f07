#pragma once
// Small scenes the physics tests share.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "agglo/engine/particles.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/lattice.hpp"

namespace agglo::test {

// Face-centred cubic cluster of cells^3 unit cells (4 spheres each) of one radius, nearest
// neighbours overlapping by `overlap` of a diameter, with velocities uniform in +-agitation (m/s).
inline ParticleStore fcc_cluster(int cells, double radius, double overlap, double agitation,
                                 std::uint64_t seed, double density = 2600.0) {
  const double spacing = 2.0 * radius * (1.0 - overlap);  // nearest-neighbour distance
  const double a = spacing * std::sqrt(2.0);              // cube edge
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-agitation, agitation);
  ParticleStore p;
  std::int64_t id = 0;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          const std::size_t n =
              p.add(id++, {a * (i + b[0]), a * (j + b[1]), a * (k + b[2])}, radius, density);
          p.set_velocity(n, {u(rng), u(rng), u(rng)});
        }
  return p;
}

// Spheres with radii uniform in [r_min, r_max] on a jittered cubic lattice of pitch 2 r_max (1 -
// overlap), so neighbours of the largest size overlap; velocities uniform in +-agitation (m/s),
// spins of the same scale over the radius.
inline ParticleStore jittered_cluster(int per_side, double r_min, double r_max, double overlap,
                                      double agitation, std::uint64_t seed,
                                      double density = 2600.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  const double pitch = 2.0 * r_max * (1.0 - overlap);
  ParticleStore p;
  std::int64_t id = 0;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int k = 0; k < per_side; ++k) {
        const double r = r_min + (r_max - r_min) * unit(rng);
        const double jitter = 0.1 * (r_max - r) + 0.01 * r_min;
        const std::size_t n = p.add(id++,
                                    {pitch * i + jitter * sym(rng), pitch * j + jitter * sym(rng),
                                     pitch * k + jitter * sym(rng)},
                                    r, density);
        p.set_velocity(n, {agitation * sym(rng), agitation * sym(rng), agitation * sym(rng)});
        p.set_angular_velocity(
            n, {agitation / r * sym(rng), agitation / r * sym(rng), agitation / r * sym(rng)});
      }
  return p;
}

// Six walls touching the outermost spheres of the scene, with the given friction.
inline void enclose_in_walls(Simulation& sim, double friction) {
  const ParticleStore& q = sim.particles();
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double c[3] = {q.x[i], q.y[i], q.z[i]};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], c[a] - q.radius[i]);
      hi[a] = std::max(hi[a], c[a] + q.radius[i]);
    }
  }
  for (int a = 0; a < 3; ++a)
    for (double side : {-1.0, 1.0}) {
      PlanarWall w;
      double n[3] = {0, 0, 0};
      n[a] = -side;
      w.normal = {n[0], n[1], n[2]};
      const double at = side < 0 ? lo[a] : hi[a];
      w.point = {at, at, at};
      w.friction = friction;
      sim.add_wall(w);
    }
}

}  // namespace agglo::test
