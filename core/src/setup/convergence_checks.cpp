#include "agglo/setup/convergence_checks.hpp"

#include <fmt/format.h>

#include "agglo/laws/damping_laws.hpp"

namespace agglo {

std::vector<std::string> convergence_warnings(const Config& c, const StabilityLimits& limits,
                                              std::size_t granule_particles) {
  std::vector<std::string> out;
  const double I = c.compress.inertial_number;
  if (!c.compress.platen_speed && I > kFastestConvergedInertialNumber)
    out.push_back(fmt::format(
        "compress.inertial_number = {} is faster than {}: at 1e-2 the peak at size ratio 5 was "
        "the platen's impact (strain 0.007 and 0.026 against 0.11-0.18; sigma_p +2 and +26 %, "
        "docs/convergence.md)",
        I, kFastestConvergedInertialNumber));
  else if (!c.compress.platen_speed && I > kPaperInertialNumber &&
           granule_particles > kLargestGranuleLoadedFaster)
    out.push_back(fmt::format(
        "compress.inertial_number = {} is faster than the default {} on a granule of {} "
        "particles: on the paper preset's 5000-particle granules 5e-3 read sigma_p +5.1 % (size "
        "ratio 1) and +5.2 % (size ratio 5) above 1e-3, beyond the scatter between such granules "
        "at size ratio 1 (docs/convergence.md); faster loading was shown harmless only up to {} "
        "particles",
        I, kPaperInertialNumber, granule_particles, kLargestGranuleLoadedFaster));
  // Mass-scaled spheres run at 0.8 x their own damping limit whatever the step.
  if (!limits.automatic && !limits.mass_scaling &&
      limits.dt > kAutoDampingSafety * limits.dt_damping)
    out.push_back(fmt::format(
        "run.dt = {:g} s is {:.2f} x the damping limit {:.3g} s: stable, but at 0.93 x it moved "
        "sigma_p by -4 to -7 % on every granule of docs/convergence.md (size ratio 1); "
        "run.dt = \"auto\" takes at most {} x",
        limits.dt, limits.dt / limits.dt_damping, limits.dt_damping, kAutoDampingSafety));
  // Only where the cap binds does it change a run (under Table 1's gamma: size ratios above 1,
  // or a cap below 1).
  const double zeta_cap = c.law_parameters[kDampingRatio];
  const bool lowered = (c.contact.damping == CappedDamping::name && zeta_cap < 1.0) ||
                       c.contact.damping == CappedPerModeDamping::name;
  if (lowered && !limits.capped.empty())
    out.push_back(fmt::format(
        "contact.damping = \"{}\" with contact.damping_ratio = {} damps less than the paper "
        "preset (\"capped\" at 1) on the {} pair classes where the cap binds: at size ratio 5 "
        "that raised sigma_p by +3 to +6 % on average (zeta_cap 0.5 and 0.2, \"capped_per_mode\"), "
        "beyond the samples' scatter (docs/convergence.md)",
        c.contact.damping, zeta_cap, limits.capped.size()));
  // The scaling acts where the step is beyond 0.8 x the damping limit (size ratios 2 and 5 under
  // the paper's dashpots); the study asks before any granule exists, so by the limits alone.
  if (limits.mass_scaling && limits.dt > kAutoDampingSafety * limits.dt_damping &&
      granule_particles > kLargestGranuleMassScaled)
    out.push_back(fmt::format(
        "compress.mass_scaling = \"damping\" on a granule of {} particles: shown within the "
        "scatter of sigma_p on granules of up to {} particles only (docs/convergence.md)",
        granule_particles, kLargestGranuleMassScaled));
  if (c.run.spring_safety > kLargestMeasuredSpringSafety)
    out.push_back(fmt::format(
        "run.spring_safety = {} is beyond the largest measured in docs/convergence.md ({})",
        c.run.spring_safety, kLargestMeasuredSpringSafety));
  return out;
}

}  // namespace agglo
