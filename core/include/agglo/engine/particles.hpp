#pragma once
// ParticleStore: the particles as a structure of arrays, one contiguous aligned vector per field,
// so the kernels stream through exactly the fields they need.
#include <cstddef>
#include <cstdint>

#include "agglo/base/aligned.hpp"
#include "agglo/base/vec3.hpp"

namespace agglo {

class ParticleStore {
 public:
  // Appends a sphere of the given radius (m) and density (kg/m^3) at rest; returns its index.
  std::size_t add(std::int64_t id, Vec3 position, double radius, double density);
  void reserve(std::size_t n);
  std::size_t size() const { return radius.size(); }
  bool empty() const { return radius.empty(); }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Vec3 force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }
  Vec3 torque(std::size_t i) const { return {tx[i], ty[i], tz[i]}; }
  double mass(std::size_t i) const { return 1.0 / inv_mass[i]; }
  double inertia(std::size_t i) const { return 1.0 / inv_inertia[i]; }
  void set_position(std::size_t i, Vec3 p);
  void set_velocity(std::size_t i, Vec3 v);
  void set_angular_velocity(std::size_t i, Vec3 w);

  double min_radius() const;
  double max_radius() const;

  // Reorders every field by `order` (new index k holds old particle order[k]).
  void permute(const std::vector<std::size_t>& order);

  AlignedVector<double> x, y, z;      // position (m)
  AlignedVector<double> vx, vy, vz;   // velocity (m/s)
  AlignedVector<double> wx, wy, wz;   // angular velocity (rad/s)
  AlignedVector<double> fx, fy, fz;   // force (N)
  AlignedVector<double> tx, ty, tz;   // torque (N m)
  AlignedVector<double> radius;       // (m)
  AlignedVector<double> inv_mass;     // (1/kg)
  AlignedVector<double> inv_inertia;  // 1 / (2/5 m R^2) (1/(kg m^2))
  AlignedVector<std::int64_t> id;     // the particle's name in files; stable under reordering
};

// Mass of a sphere of radius r (m) and density rho (kg/m^3).
double sphere_mass(double radius, double density);

}  // namespace agglo
