#pragma once
// Hertz's normal force between elastic spheres of one material
// (docs/model.md#other-laws-beside-the-papers; as LAMMPS's pair_style granular hertz/material):
//   f_e = (4/3) E* a delta,  a = sqrt(R* delta),  delta = -h,  E* = E / (2 (1 - nu^2)),
// so f_e = K delta^(3/2) with the pair's constant K = (4/3) E* sqrt(R*). Its parameters: E and nu
// (laws/elastic_material.hpp: contact.youngs_modulus, contact.poisson_ratio).
#include <cmath>
#include <string_view>

#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/elastic_material.hpp"

namespace agglo {

// E* of two bodies of the material (a wall is of the particles' material).
inline double hertz_modulus(const ContactParams& c) {
  const double nu = c.laws[kPoissonRatio];
  return c.laws[kYoungsModulus] / (2.0 * (1.0 - nu * nu));
}

struct HertzNormal {
  static constexpr std::string_view name = "hertz";
  static constexpr const LawParameter* parameters[] = {&kYoungsModulus, &kPoissonRatio};
  static constexpr bool per_pair = true;
  static constexpr bool needs_root = true;
  static double constant(const ContactParams& c, double effective_radius) {
    return (4.0 / 3.0) * hertz_modulus(c) * std::sqrt(effective_radius);
  }
  static double elastic(double, double constant, double h, double root) {
    return (constant * root) * -h;
  }
  static double stiffness(const ContactParams& c, double effective_radius, double depth) {
    return 1.5 * constant(c, effective_radius) * std::sqrt(depth);
  }
  // scale (2/5) f delta at delta = (f / K)^(2/3).
  static double energy_at_force(const ContactParams& c, double effective_radius, double f,
                                double scale) {
    const double depth = std::cbrt(std::pow(f / constant(c, effective_radius), 2.0));
    return scale * 0.4 * f * depth;
  }
};

}  // namespace agglo
