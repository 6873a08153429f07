#include "agglo/setup/speed_notes.hpp"

#include <fmt/format.h>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/laws/damping_capped.hpp"

namespace agglo {

std::vector<std::string> slow_setting_notes(const Config& config, bool tangential,
                                            bool scale_masses) {
  std::vector<std::string> out;
  // Only the automatic step follows the dashpots; a given run.dt is the user's to choose.
  if (config.run.dt || scale_masses || config.contact.damping == CappedDamping::name) return out;
  const double d_max = config.particles.d_max;
  const SizeClasses sizes{0.5 * d_max / config.particles.size_ratio, 0.5 * d_max,
                          config.particles.density, 0.0, tangential};
  const auto step = [&](const Config& c) {
    return choose_time_step(ContactParams::from(c), sizes, std::nullopt, c.run.dt_max,
                            c.run.spring_safety);
  };
  const StabilityLimits chosen = step(config);
  Config capped = config;
  capped.contact.damping = std::string(CappedDamping::name);
  const double alternative = step(capped).dt;
  if (alternative > kSlowStepRatio * chosen.dt)
    out.push_back(fmt::format(
        "contact.damping = \"{}\": the dashpots of the {:.3g} um spheres set the step to {:.3g} s, "
        "{:.1f} x below the {:.3g} s of \"capped\" (the default: the same gamma wherever it is "
        "within {} x critical, contact.damping_ratio), so the run takes about {:.1f} x the steps "
        "(docs/model.md#time-step-and-stability)",
        config.contact.damping, 2e6 * chosen.radius_damping, chosen.dt, alternative / chosen.dt,
        alternative, config.law_parameters[kDampingRatio], alternative / chosen.dt));
  return out;
}

}  // namespace agglo
