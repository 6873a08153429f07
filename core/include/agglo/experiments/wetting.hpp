#pragma once
// What the compression and the impact test do alike before their load (docs/model.md#compression,
// #impact-test): put the configured liquid on the granule, and judge when it has relaxed.
#include <cstdint>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/liquid/liquid.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

// How much liquid went on and how it sat at activation (run.json, summary.json).
struct Wetting {
  double liquid_volume = 0;     // V_L (m^3)
  double volume_ratio = 0;      // V_L over the solid volume
  double rupture_distance = 0;  // longest h_max at activation (m)
  std::uint64_t bonds = 0;      // bonds at activation
  PendularCheck pendular;
};

// Activates the liquid of config.liquid on the scene (liquid.amount: a ratio to the solid volume
// `solid`, or the volume whose uniform rupture distance is liquid.debonding_distance d_max). No
// liquid at all leaves the scene dry.
Wetting wet_granule(Simulation& sim, const Config& config, double solid);

// The kinetic energy per particle below which a granule counts as at rest: 1e-4 of the elastic
// energy of a contact between two spheres of the mean radius that carries the bridge law's
// contact force at that radius (J).
double rest_energy_per_particle(const ContactParams& params, double mean_radius);

// Steps between the checks of rest during a relaxation.
inline constexpr std::uint64_t kRelaxCheckEvery = 100;

}  // namespace agglo
