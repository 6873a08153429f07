#include "agglo/experiments/wetting.hpp"

#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"

namespace agglo {

namespace {
constexpr double kRestEnergyFraction = 1e-4;
}

Wetting wet_granule(Simulation& sim, const Config& config, double solid) {
  Wetting w;
  if (config.liquid.amount == LiquidAmount::volume_ratio)
    w.liquid_volume = config.liquid.volume_ratio * solid;  // liquid_volume's own product
  else
    w.liquid_volume = liquid_volume_for_rupture_distance(
        sim, *config.liquid.debonding_distance * config.particles.d_max,
        config.capillary.contact_angle);
  w.volume_ratio = w.liquid_volume / solid;
  if (w.liquid_volume > 0.0) {
    LiquidParams lp;
    lp.mode = config.liquid.mode;
    lp.total_volume = w.liquid_volume;
    lp.update_every = config.liquid.update_every;
    lp.contact_angle = config.capillary.contact_angle;
    sim.activate_liquid(lp);
    w.rupture_distance = sim.liquid()->longest_rupture_distance(sim);
    w.bonds = sim.liquid()->counters(sim).bonds;
    w.pendular = pendular_check(sim);
  }
  return w;
}

double rest_energy_per_particle(const ContactParams& params, double mean_radius) {
  double force_per_radius = 0.0;
  with_bridge_law(params.bridge_law,
                  [&]<class Law>(Law) { force_per_radius = Law::force_per_radius(params); });
  const double kappa_r = force_per_radius * mean_radius;
  double energy = 0.0;
  with_law<NormalLaws>(params.normal_law, [&]<class Normal>(Normal) {
    energy = Normal::energy_at_force(params, 0.5 * mean_radius, kappa_r, kRestEnergyFraction);
  });
  return energy;
}

}  // namespace agglo
