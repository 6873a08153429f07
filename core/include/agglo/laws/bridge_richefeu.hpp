#pragma once
// The paper's bridge (SPEC §2, eq. 2-4; Richefeu, Radjai & El Youssoufi 2006):
//   f_c = -kappa R_g exp(-h / lambda),  R_g = sqrt(R_i R_j),
//   lambda = c_lambda r^(-1/2) sqrt(V_b / R_h),  r = max(R_i/R_j, R_j/R_i),
//   R_h = 2 R_i R_j / (R_i + R_j).
// Keys: capillary.kappa, capillary.lambda_prefactor (c_lambda).
#include <algorithm>
#include <cmath>
#include <string_view>

#include "agglo/contact_params.hpp"
#include "agglo/laws/bridge.hpp"

namespace agglo {

struct RichefeuBridge {
  static constexpr std::string_view name = "richefeu";

  // shape_a = c_lambda r^(-1/2), shape_b = R_h (m).
  static BridgeConstants constants(const ContactParams& c, double r_i, double r_j) {
    const double size_ratio = std::max(r_i / r_j, r_j / r_i);
    return {-c.kappa * std::sqrt(r_i * r_j), c.lambda_prefactor / std::sqrt(size_ratio),
            2.0 * r_i * r_j / (r_i + r_j)};
  }
  // -h / lambda.
  static double decay_argument(double h, double bond_volume, double decay_prefactor,
                               double harmonic_radius) {
    return -h / decay_length(decay_prefactor, harmonic_radius, bond_volume);
  }
  static double decay(double x) { return std::exp(x); }
  static constexpr bool scalar_decay = true;  // no vector exp gives std::exp's bits
  static double force_per_radius(const ContactParams& c) { return c.kappa; }
};

}  // namespace agglo
