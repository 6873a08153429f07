#pragma once
// The force laws of docs/model.md#contact-forces as pure functions: no state, no threads. The pair
// and wall kernels repeat their expressions term for term, branch-free (engine/forces.cpp); the
// kernels' test reference calls them, and the unit tests check them against the equations
// evaluated by hand. The capillary bridge laws a run chooses from are in laws/ (bridge.hpp);
// eq. 2-4 written with an explicit decay length and rupture distance stay here, for the tests.
//
// Sign conventions (docs/model.md#contact-geometry and #contact-forces): h is the signed gap
// (h < 0 is an overlap of depth -h); n points from i to j; a positive normal force is repulsive;
// the force on j is f_n n + f_t, the force on i its opposite.
#include <algorithm>
#include <cmath>

#include "agglo/base/exponential.hpp"
#include "agglo/base/vec3.hpp"

namespace agglo {

// Elastic repulsion f_e = k_n max(0, -h) (N).
inline double normal_elastic(double k_n, double h) {
  return h < 0.0 ? -k_n * h : 0.0;
}

// Viscous normal damping f_d = -gamma_n v_n while in contact (N); v_n > 0 is separating.
inline double normal_damping(double gamma_n, double v_n, double h) {
  return h < 0.0 ? -gamma_n * v_n : 0.0;
}

// Rupture distance of a bridge of volume V_b (m^3), eq. 3: h_max = (1 + theta/2) V_b^(1/3) (m).
inline double rupture_distance(double contact_angle, double bond_volume) {
  return (1.0 + 0.5 * contact_angle) * std::cbrt(bond_volume);
}

// Decay length of the capillary force, eq. 4 with h(r) = r^(-1/2):
// lambda = c_lambda r^(-1/2) sqrt(V_b / R_h).
inline double decay_length(double decay_prefactor, double harmonic_radius, double bond_volume) {
  return decay_prefactor * std::sqrt(bond_volume / harmonic_radius);
}
inline double decay_length(double lambda_prefactor, double r_i, double r_j, double bond_volume) {
  const double size_ratio = std::max(r_i / r_j, r_j / r_i);
  return decay_length(lambda_prefactor / std::sqrt(size_ratio), 2.0 * r_i * r_j / (r_i + r_j),
                      bond_volume);
}

// Capillary force of a liquid bond, eq. 2 (N, negative: attractive). R_g = sqrt(R_i R_j).
inline double capillary_force(double kappa, double geometric_radius, double h, double lambda,
                              double h_max) {
  if (h < 0.0) return -kappa * geometric_radius;
  if (h <= h_max) return -kappa * geometric_radius * exponential(-h / lambda);
  return 0.0;
}

// Whether a bridge of volume V_b still holds at gap h: h <= h_max(V_b), compared as
// (h / (1 + theta/2))^3 <= V_b so no cube root is taken (the kernel asks this for every bond, every
// step). Always true in contact.
inline bool within_rupture_distance(double h, double bond_volume, double contact_angle) {
  if (h <= 0.0) return true;
  const double g = h / (1.0 + 0.5 * contact_angle);
  return g * g * g <= bond_volume;
}

// Strictly below the rupture distance, h < h_max(V_b): the uniform rule's test
// (docs/model.md#how-it-is-shared-out).
inline bool below_rupture_distance(double h, double bond_volume, double contact_angle) {
  if (h <= 0.0) return true;
  const double g = h / (1.0 + 0.5 * contact_angle);
  return g * g * g < bond_volume;
}

// m (1/m + R^2/I) for a solid sphere: the contact point of a pair moves tangentially as if its
// effective mass were m* / 3.5, spin included.
inline constexpr double kSphereTangentialMobility = 3.5;

// The tangential spring xi carried over from the last step, turned into the current tangent plane
// (normal n) with its length kept, so a rolling pair does not lose or gain stored elastic energy.
inline Vec3 spring_onto_tangent_plane(Vec3 spring, Vec3 n) {
  const double length2 = norm2(spring);
  const Vec3 projected = spring - dot(spring, n) * n;
  const double projected2 = norm2(projected);
  if (projected2 <= 0.0) return {};
  return std::sqrt(length2 / projected2) * projected;
}

struct TangentialForce {
  Vec3 force;   // f_t on j (N)
  Vec3 spring;  // xi after the Coulomb reset (m)
  bool sliding = false;
};

// Eq. 5: trial f_t* = -(k_t xi + gamma_t v_t); threshold mu max(0, f_e + f_d); when the trial
// exceeds it, f_t is the threshold along f_t* and the spring is reset to -(f_t + gamma_t v_t)/k_t.
inline TangentialForce tangential_force(double k_t, double gamma_t, double friction,
                                        double elastic_plus_damping, Vec3 spring, Vec3 v_t) {
  const Vec3 trial = -(k_t * spring + gamma_t * v_t);
  const double limit = friction * std::max(0.0, elastic_plus_damping);
  const double magnitude = norm(trial);
  if (magnitude <= limit) return {trial, spring, false};
  const Vec3 force = (limit / magnitude) * trial;
  return {force, (-1.0 / k_t) * (force + gamma_t * v_t), true};
}

}  // namespace agglo
