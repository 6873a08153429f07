// Two wet spheres pulled apart, built against an installed Agglo (find_package(Agglo)): a
// Simulation of two 10 µm spheres in contact with the paper's laws (Table 1), the liquid put on
// by the uniform rule (one bond holding all of it), then the second sphere moved away step by
// step. At each gap the engine's capillary force is printed beside Richefeu's law worked out here
// from its closed form, f_c = -kappa R_g exp(-h / lambda) with lambda = c_lambda sqrt(V_b / R_h)
// for equal spheres; the program fails (exit 1) if they differ by more than 1e-12 relative, or if
// the bond is still there beyond its rupture distance h_max = (1 + theta/2) V_b^(1/3).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "agglo/base/version.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/liquid/liquid.hpp"
#include "agglo/setup/config.hpp"

int main() {
  using namespace agglo;
  const Config config;  // Table 1 of the paper: the engine's defaults
  const double radius = 5e-6, density = config.particles.density;
  ParticleStore spheres;
  spheres.add(0, {0, 0, 0}, radius, density);
  spheres.add(1, {2 * radius, 0, 0}, radius, density);  // touching: gap 0

  const double bond_volume = 1e-17;             // m^3: V_L, all in one bond
  const double h_max = std::cbrt(bond_volume);  // contact angle 0
  const double skin = Simulation::default_skin(spheres);
  Simulation sim(std::move(spheres), ContactParams(config), 1e-9, skin);
  sim.set_interaction_range(1.5 * h_max);
  LiquidParams liquid;
  liquid.total_volume = bond_volume;
  sim.activate_liquid(liquid);

  const double kappa = config.capillary.kappa_value();
  const double lambda = 0.9 * std::sqrt(bond_volume / radius);  // c_lambda = 0.9, R_h = R, r = 1
  std::printf("agglo %s\n  gap (nm)   f_c, Agglo (N)      f_c, closed form (N)\n",
              version_text().c_str());
  int failures = 0;
  for (int k = 1; k <= 12; ++k) {
    const double target = h_max * k / 10.0;  // through h_max and beyond
    // Quasi-static: placed at the gap and at rest, then one step (forces, then the liquid rule,
    // which breaks a bond past h_max); the step moves the spheres by less than a picometre, so
    // the law is evaluated at the gap the engine itself reports.
    sim.particles().set_position(0, {0, 0, 0});
    sim.particles().set_position(1, {2 * radius + target, 0, 0});
    for (std::size_t i = 0; i < 2; ++i)
      sim.particles().set_velocity(i, {0, 0, 0});
    sim.step();
    const double gap = sim.pair_forces().gap[0];
    const double engine = sim.pair_forces().capillary(0);
    const double law = gap <= h_max ? -kappa * radius * std::exp(-gap / lambda) : 0.0;
    const bool ok = std::abs(engine - law) <= 1e-12 * std::abs(law);
    failures += !ok;
    std::printf("  %8.2f   %+.12e   %+.12e %s\n", gap * 1e9, engine, law, ok ? "" : "  <- differs");
  }
  if (sim.liquid()->counters(sim).bonds != 0) {
    std::printf("wet_pair: the bond outlived its rupture distance\n");
    ++failures;
  }
  if (failures)
    std::printf("wet_pair: %d checks failed\n", failures);
  else
    std::printf("wet_pair: the engine follows the law, and the bond broke past h_max\n");
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
