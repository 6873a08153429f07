#include "agglo/convergence_checks.hpp"

#include <fmt/format.h>

namespace agglo {

std::vector<std::string> convergence_warnings(const Config& c, const StabilityLimits& limits) {
  std::vector<std::string> out;
  const double I = c.compress.inertial_number;
  if (!c.compress.platen_speed && I > kFastestMeasuredInertialNumber)
    out.push_back(
        fmt::format("compress.inertial_number = {} is faster than any loading measured in "
                    "docs/convergence.md (at most {}); sigma_p is not shown converged there",
                    I, kFastestMeasuredInertialNumber));
  if (!limits.automatic && limits.dt > kAutoDampingSafety * limits.dt_damping)
    out.push_back(fmt::format(
        "run.dt = {:g} s is {:.2f} x the damping limit {:.3g} s: stable, but at 0.93 x it moved "
        "sigma_p by -4 to -5 % on every granule of docs/convergence.md (size ratio 1); "
        "run.dt = \"auto\" takes at most {} x",
        limits.dt, limits.dt / limits.dt_damping, limits.dt_damping, kAutoDampingSafety));
  if (c.run.spring_safety > kLargestMeasuredSpringSafety)
    out.push_back(fmt::format(
        "run.spring_safety = {} is beyond the largest measured in docs/convergence.md ({})",
        c.run.spring_safety, kLargestMeasuredSpringSafety));
  return out;
}

}  // namespace agglo
