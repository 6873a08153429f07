#pragma once
// Mindlin's tangential stiffness of a Hertz contact (docs/model.md#other-laws-beside-the-papers;
// as LAMMPS's pair_style granular tangential mindlin): k_t = 8 G* a, a = sqrt(R* delta),
// G* = E / (4 (2 - nu) (1 + nu)) for two bodies of one material; the pair's constant is
// 8 G* sqrt(R*). The spring's history and the Coulomb test are eq. 5's. Its parameters: E and nu
// (laws/elastic_material.hpp), as Hertz's.
#include <cmath>
#include <string_view>

#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/elastic_material.hpp"

namespace agglo {

inline double mindlin_modulus(const ContactParams& c) {
  const double nu = c.laws[kPoissonRatio];
  return c.laws[kYoungsModulus] / (4.0 * (2.0 - nu) * (1.0 + nu));
}

struct MindlinTangential {
  static constexpr std::string_view name = "mindlin";
  static constexpr const LawParameter* parameters[] = {&kYoungsModulus, &kPoissonRatio};
  static constexpr bool per_pair = true;
  static constexpr bool needs_root = true;
  static double constant(const ContactParams& c, double effective_radius) {
    return 8.0 * mindlin_modulus(c) * std::sqrt(effective_radius);
  }
  static double stiffness(double, double constant, double root) { return constant * root; }
};

}  // namespace agglo
