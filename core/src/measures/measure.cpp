#include "agglo/measures/measure.hpp"

#include <cmath>

#include "agglo/base/reduce.hpp"
#include "agglo/engine/neighbors.hpp"

namespace agglo {

namespace {
struct Sum3 {
  double x = 0, y = 0, z = 0;
  Sum3& operator+=(const Sum3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
};
Vec3 to_vec(Sum3 s) {
  return {s.x, s.y, s.z};
}
}  // namespace

double kinetic_energy(const ParticleStore& p) {
  return ordered_sum<double>(p.size(), [&](std::size_t i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double w2 = p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
    return 0.5 * (v2 / p.inv_mass[i] + w2 / p.inv_inertia[i]);
  });
}

Vec3 linear_momentum(const ParticleStore& p) {
  return to_vec(ordered_sum<Sum3>(p.size(), [&](std::size_t i) {
    const double m = 1.0 / p.inv_mass[i];
    return Sum3{m * p.vx[i], m * p.vy[i], m * p.vz[i]};
  }));
}

Vec3 angular_momentum(const ParticleStore& p) {
  return to_vec(ordered_sum<Sum3>(p.size(), [&](std::size_t i) {
    const Vec3 l = cross(p.position(i), (1.0 / p.inv_mass[i]) * p.velocity(i)) +
                   (1.0 / p.inv_inertia[i]) * p.angular_velocity(i);
    return Sum3{l.x, l.y, l.z};
  }));
}

std::size_t contact_count(const PairForces& f) {
  return ordered_sum<std::size_t>(f.gap.size(),
                                  [&](std::size_t q) -> std::size_t { return f.gap[q] < 0.0; });
}

Coordination contact_coordination(const ParticleStore& p) {
  if (p.size() < 2)
    return coordination(p.size(), 0, std::vector<int>{}, std::vector<int>{},
                        [](std::size_t) { return false; });
  PairList pairs;
  pairs.build(p, 0.0, 0.01 * p.min_radius());
  return coordination(p.size(), pairs.size(), pairs.first, pairs.second, [&](std::size_t q) {
    const int i = pairs.first[q], j = pairs.second[q];
    const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
    return std::sqrt(dx * dx + dy * dy + dz * dz) < p.radius[i] + p.radius[j];
  });
}

PlatenContact platen_contact(const ParticleStore& p, const PlanarWall& platen) {
  PlatenContact c;
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (platen.gap(p.position(i), p.radius[i]) < 0.0) {
      ++c.particles;
      sx += p.x[i];
      sy += p.y[i];
    }
  if (c.particles == 0) return c;
  const double n = static_cast<double>(c.particles), cx = sx / n, cy = sy / n;
  double rho2 = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (platen.gap(p.position(i), p.radius[i]) < 0.0)
      rho2 += (p.x[i] - cx) * (p.x[i] - cx) + (p.y[i] - cy) * (p.y[i] - cy);
  c.radius = std::sqrt(2.0 * rho2 / n);
  return c;
}

}  // namespace agglo
