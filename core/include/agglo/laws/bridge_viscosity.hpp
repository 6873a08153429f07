#pragma once
// The bridge's viscous force (docs/model.md#capillary-bridges; its parameter capillary.viscosity =
// eta, 0 by default: the paper's model has none): Reynolds lubrication between two spheres joined
// by a liquid bond,
//   f_v = -6 pi eta R*^2 v_n / max(h, h_min),  R* = R_i R_j / (R_i + R_j),  h_min = 0.01 R*,
// along n, on every bonded pair (in contact, h < h_min, it is the dashpot at h_min); v_n > 0
// separating, so it resists both separation and approach. For equal spheres of radius R it is
// (3/2) pi eta R^2 v_n / h. The walls are dry and take none. It is not part of the Coulomb
// threshold (mu (f_e + f_d), eq. 5), as the capillary force is not. Its dashpot at h_min counts in
// the damping limit of the step (stability.cpp).
#include <algorithm>
#include <numbers>

#include "agglo/laws/law_parameter.hpp"

namespace agglo {

inline constexpr LawParameter kBridgeViscosity{
    .section = "capillary",
    .key = "viscosity",
    .default_value = 0.0,
    .lo = 0.0,
    .allowed = ">= 0",
    .unit = "Pa s",
    .doc =
        "eta of the bridges' lubrication force ([model](model.md#capillary-bridges)); 0: none, "
        "the paper's model"};

// Not chosen from a list: on with any bridge law where eta > 0 (an extra pass of forces.cpp).
struct BridgeViscosity {
  static constexpr const LawParameter* parameters[] = {&kBridgeViscosity};
};

struct LubricationConstants {
  double coefficient;  // 6 pi eta R*^2 (N s)
  double gap_floor;    // h_min = 0.01 R* (m)
};

inline LubricationConstants lubrication_constants(double viscosity, double r_i, double r_j) {
  const double reduced_radius = r_i * r_j / (r_i + r_j);
  return {6.0 * std::numbers::pi * viscosity * reduced_radius * reduced_radius,
          0.01 * reduced_radius};
}

// f_v of a bonded pair at gap h closing or opening at v_n (N).
inline double lubrication_force(const LubricationConstants& l, double v_n, double h) {
  return -l.coefficient * v_n / std::max(h, l.gap_floor);
}

// The largest dashpot it puts on a pair (N s/m): the one at h_min.
inline double lubrication_damping(const LubricationConstants& l) {
  return l.coefficient / l.gap_floor;
}

}  // namespace agglo
