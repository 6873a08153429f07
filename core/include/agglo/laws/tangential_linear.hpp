#pragma once
// The paper's tangential spring (eq. 5): a constant k_t. Key: contact.k_t.
#include <string_view>

#include "agglo/engine/contact_params.hpp"

namespace agglo {

struct LinearTangential {
  static constexpr std::string_view name = "linear";
  static constexpr bool per_pair = false;
  static constexpr bool needs_root = false;
  static double constant(const ContactParams&, double) { return 0.0; }
  static double stiffness(double k_t, double, double) { return k_t; }
};

}  // namespace agglo
