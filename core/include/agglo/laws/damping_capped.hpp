#pragma once
// Table 1's dashpots capped at zeta_cap times critical (contact.damping = "capped", the paper
// preset's): min(gamma, 2 zeta_cap sqrt(k_n m*)) for each. The tangential dashpot is capped with
// k_n too: the cap is a stability device, and with k_n Table 1's gamma_t stays untouched for
// 10 µm pairs (with k_t it would be cut to 0.93 of itself). Below 1, or at size ratios above 1,
// the cap binds on the small pairs: the stability record lists where.
#include <algorithm>
#include <string_view>

#include "agglo/laws/damping.hpp"

namespace agglo {

struct CappedDamping {
  static constexpr std::string_view name = "capped";
  static constexpr bool caps = true;
  static constexpr const LawParameter* parameters[] = {&kDampingRatio};
  static Dashpots dashpots(const ContactParams& c, Stiffnesses k, double effective_mass) {
    const double cap = damping_of_ratio(c.laws[kDampingRatio], k.normal, effective_mass);
    return {std::min(c.gamma_n, cap), std::min(c.gamma_t, cap)};
  }
};

}  // namespace agglo
