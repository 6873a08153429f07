#pragma once
// Table 1's dashpots as they are (contact.damping = "viscous"): gamma_n and gamma_t, whatever the
// pair's mass.
#include <string_view>

#include "agglo/laws/damping.hpp"

namespace agglo {

struct ViscousDamping {
  static constexpr std::string_view name = "viscous";
  static constexpr bool caps = false;
  static Dashpots dashpots(const ContactParams& c, Stiffnesses, double) {
    return {c.gamma_n, c.gamma_t};
  }
};

}  // namespace agglo
