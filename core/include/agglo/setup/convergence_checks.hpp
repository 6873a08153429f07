#pragma once
// The numerical settings that the convergence study (docs/convergence.md) measured to move sigma_p
// beyond its sample scatter: a warning for each, naming the key, the value and what was measured.
// Warnings, not refusals: a convergence study picks such settings on purpose.
#include <cstddef>
#include <string>
#include <vector>

#include "agglo/engine/stability.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

// The fastest loading shown harmless: at I = 1e-2 the peak at size ratio 5 was the platen's
// impact (2000-particle granules, mu = 0.4).
inline constexpr double kFastestConvergedInertialNumber = 5e-3;
// The default loading speed (compress.inertial_number's, docs/model.md#compression), and the
// largest granule on which a faster one, up to kFastestConvergedInertialNumber, kept sigma_p within
// the samples' scatter: on the paper preset's 5000-particle granules I = 5e-3 read sigma_p 5 % high
// at size ratios 1 and 5, beyond the scatter between such granules at size ratio 1.
inline constexpr double kPaperInertialNumber = 1e-3;
inline constexpr std::size_t kLargestGranuleLoadedFaster = 2000;
// The largest granule on which compress.mass_scaling = "damping" kept sigma_p within the scatter:
// four 2000-particle granules at size ratios 2 and 5 (I = 5e-3 and 1e-3), and five of the paper
// preset's 5000-particle granules at size ratio 5 and I = 1e-3 (+2.2 +- 6.4 %, median +0.1 %,
// both signs, against a scatter of 2.4 % between them; one of the five +13 %).
inline constexpr std::size_t kLargestGranuleMassScaled = 5000;
// The largest spring safety measured (size ratio 5, zeta_cap = 0.2).
inline constexpr double kLargestMeasuredSpringSafety = 0.3;

// `limits`: the step the run takes (CompressionTest::stability()); `granule_particles`: the
// granule's size (the granule file's, or granule.particles before it is made).
std::vector<std::string> convergence_warnings(const Config& config, const StabilityLimits& limits,
                                              std::size_t granule_particles);

}  // namespace agglo
