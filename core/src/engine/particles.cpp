#include "agglo/engine/particles.hpp"

#include <algorithm>
#include <numbers>

namespace agglo {

double sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

void ParticleStore::reserve(std::size_t n) {
  for (auto* f : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &inv_mass, &inv_inertia})
    f->reserve(n);
  id.reserve(n);
}

std::size_t ParticleStore::add(std::int64_t particle_id, Vec3 p, double r, double density) {
  const double m = sphere_mass(r, density);
  x.push_back(p.x);
  y.push_back(p.y);
  z.push_back(p.z);
  for (auto* f : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz})
    f->push_back(0.0);
  radius.push_back(r);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  id.push_back(particle_id);
  return radius.size() - 1;
}

void ParticleStore::set_position(std::size_t i, Vec3 p) {
  x[i] = p.x;
  y[i] = p.y;
  z[i] = p.z;
}
void ParticleStore::set_velocity(std::size_t i, Vec3 v) {
  vx[i] = v.x;
  vy[i] = v.y;
  vz[i] = v.z;
}
void ParticleStore::set_angular_velocity(std::size_t i, Vec3 w) {
  wx[i] = w.x;
  wy[i] = w.y;
  wz[i] = w.z;
}

double ParticleStore::min_radius() const {
  return radius.empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}
double ParticleStore::max_radius() const {
  return radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}

namespace {
template <class V>
void apply_order(V& field, const std::vector<std::size_t>& order) {
  V out(field.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    out[k] = field[order[k]];
  field.swap(out);
}
}  // namespace

void ParticleStore::permute(const std::vector<std::size_t>& order) {
  for (auto* f : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &inv_mass, &inv_inertia})
    apply_order(*f, order);
  apply_order(id, order);
}

}  // namespace agglo
