#pragma once
// Willett, Adans, Johnson & Seville (Langmuir 16, 9396, 2000), the closed form of
// docs/model.md#capillary-bridges:
//   f_c = -2 pi gamma_s cos(theta) R_h / (1 + 1.05 S + 2.5 S^2),  S = h sqrt(R_h / V_b),
//   R_h = 2 R_i R_j / (R_i + R_j); -2 pi gamma_s cos(theta) R_h in contact.
// Rupture at eq. 3's h_max (Lian et al. 1993), as every law (bridge.hpp).
// Keys: capillary.surface_tension (gamma_s), capillary.contact_angle (theta); kappa and
// lambda_prefactor are not read (not even by the relaxation's criterion: force_per_radius).
#include <cmath>
#include <numbers>
#include <string_view>

#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/bridge.hpp"

namespace agglo {

struct WillettBridge {
  static constexpr std::string_view name = "willett";

  // shape_a = R_h (m); shape_b unused.
  static BridgeConstants constants(const ContactParams& c, double r_i, double r_j) {
    const double harmonic_radius = 2.0 * r_i * r_j / (r_i + r_j);
    return {
        -2.0 * std::numbers::pi * c.surface_tension * std::cos(c.contact_angle) * harmonic_radius,
        harmonic_radius, 0.0};
  }
  // S = h sqrt(R_h / V_b), the gap in units of the bridge's own length.
  static double bond_scale(double bond_volume, double harmonic_radius, double) {
    return std::sqrt(harmonic_radius / bond_volume);
  }
  static double decay_argument(double h, double inverse_length) { return h * inverse_length; }
  static double decay(double s) { return 1.0 / (1.0 + 1.05 * s + 2.5 * s * s); }
  static double force_per_radius(const ContactParams& c) {
    return 2.0 * std::numbers::pi * c.surface_tension * std::cos(c.contact_angle);
  }
};

}  // namespace agglo
