#pragma once
// The numerical settings that the convergence study (docs/convergence.md) measured to move sigma_p
// beyond its sample scatter: a warning for each, naming the key, the value and what was measured.
// Warnings, not refusals: a convergence study picks such settings on purpose.
#include <string>
#include <vector>

#include "agglo/config.hpp"
#include "agglo/stability.hpp"

namespace agglo {

// The fastest loading shown harmless: at I = 1e-2 the peak at size ratio 5 was the platen's
// impact (2000-particle granules, mu = 0.4).
inline constexpr double kFastestConvergedInertialNumber = 5e-3;
// The largest spring safety measured (size ratio 5, zeta_cap = 0.2).
inline constexpr double kLargestMeasuredSpringSafety = 0.3;

// `limits`: the step the run takes (CompressionTest::stability()).
std::vector<std::string> convergence_warnings(const Config& config, const StabilityLimits& limits);

}  // namespace agglo
