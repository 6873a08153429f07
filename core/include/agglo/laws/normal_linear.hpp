#pragma once
// The paper's normal spring (eq. 1): f_e = k_n (-h). Key: contact.k_n.
#include <string_view>

#include "agglo/engine/contact_params.hpp"

namespace agglo {

struct LinearNormal {
  static constexpr std::string_view name = "linear";
  static constexpr bool per_pair = false;
  static constexpr bool needs_root = false;
  static double constant(const ContactParams&, double) { return 0.0; }
  static double elastic(double k_n, double, double h, double) { return -k_n * h; }
  static double stiffness(const ContactParams& c, double, double) { return c.k_n; }
  // scale f^2 / (2 k_n), the product in this order (the relaxation's threshold, bit for bit).
  static double energy_at_force(const ContactParams& c, double, double f, double scale) {
    return scale * f * f / (2.0 * c.k_n);
  }
};

}  // namespace agglo
