#pragma once
// "capped" with the tangential dashpot capped at zeta_cap times the critical damping of the
// tangential mode itself (contact.damping = "capped_per_mode"): 2 zeta_cap sqrt(k_t m* / 3.5),
// stiffness k_t and the contact point's mass with spin (kSphereTangentialMobility). At size ratios
// 2 and 5 that halves the tangential dashpot of the capped classes, whose rate (counted 3.5x) is
// what sets the damping limit of the step (stability.hpp), so the step is about twice as long; at
// 10 µm it also halves Table 1's gamma_t, which is twice critical for that mode. Off by default:
// it raised sigma_p at size ratio 5 beyond the samples' scatter (docs/convergence.md).
#include <algorithm>
#include <cmath>
#include <string_view>

#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/damping.hpp"
#include "agglo/laws/damping_capped.hpp"

namespace agglo {

struct CappedPerModeDamping {
  static constexpr std::string_view name = "capped_per_mode";
  static constexpr bool caps = true;
  static constexpr const LawParameter* parameters[] = {&kDampingRatio};
  static Dashpots dashpots(const ContactParams& c, Stiffnesses k, double effective_mass) {
    // k_t m* / 3.5 in this order: the bits of the runs made before damping laws were files.
    const double tangential_cap =
        2.0 * c.laws[kDampingRatio] *
        std::sqrt(k.tangential * effective_mass / kSphereTangentialMobility);
    return {CappedDamping::dashpots(c, k, effective_mass).normal,
            std::min(c.gamma_t, tangential_cap)};
  }
};

}  // namespace agglo
