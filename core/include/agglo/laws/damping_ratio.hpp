#pragma once
// Dashpots at a fixed ratio to critical (contact.damping = "ratio"): 2 zeta sqrt(k_n m*) for the
// normal and the tangential dashpot alike (zeta = contact.damping_ratio), Table 1's gammas unused.
#include <string_view>

#include "agglo/laws/damping.hpp"

namespace agglo {

struct RatioDamping {
  static constexpr std::string_view name = "ratio";
  static constexpr bool caps = false;
  static constexpr const LawParameter* parameters[] = {&kDampingRatio};
  static Dashpots dashpots(const ContactParams& c, Stiffnesses k, double effective_mass) {
    const double d = damping_of_ratio(c.laws[kDampingRatio], k.normal, effective_mass);
    return {d, d};
  }
};

}  // namespace agglo
