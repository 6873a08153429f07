#include "agglo/measures/stress.hpp"

#include "agglo/base/reduce.hpp"

namespace agglo {

namespace {
struct Moment {
  double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  Moment& operator+=(const Moment& o) {
    for (int k = 0; k < 9; ++k)
      m[k] += o.m[k];
    return *this;
  }
};
Moment outer(Vec3 f, Vec3 l) {
  return {{f.x * l.x, f.x * l.y, f.x * l.z, f.y * l.x, f.y * l.y, f.y * l.z, f.z * l.x, f.z * l.y,
           f.z * l.z}};
}
}  // namespace

Eigen::Matrix3d stress_moment(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  Moment total = ordered_sum<Moment>(pairs.size(), [&](std::size_t q) {
    const int i = pairs.first[q], j = pairs.second[q];
    return outer(f.force(q), p.position(j) - p.position(i));
  });
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const PlanarWall& wall = sim.walls()[w];
    const WallContacts& c = sim.wall_contacts()[w];
    total += ordered_sum<Moment>(p.size(), [&](std::size_t i) {
      const Vec3 fw{c.force_x[i], c.force_y[i], c.force_z[i]};
      if (fw.x == 0.0 && fw.y == 0.0 && fw.z == 0.0) return Moment{};
      // From the centre to the contact point on the plane, along -normal.
      const double distance = dot(p.position(i) - wall.point, wall.normal);
      return outer(fw, -distance * wall.normal);
    });
  }
  Eigen::Matrix3d s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      s(r, c) = total.m[3 * r + c];
  return s;
}

}  // namespace agglo
