// The impact test (docs/model.md#impact-test) against numbers worked out by hand: the linear
// spring-dashpot's restitution, a bridge's work of separation, the energy budget's balance, the
// fragments at the two ends of the velocity range, and the same bits on any thread count and
// across a checkpoint.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/impact.hpp"
#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/measures/energy_budget.hpp"
#include "app_runner.hpp"
#include "files.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

constexpr double kRadius = 5e-6, kDensity = 2600.0;

double sphere_mass(double r) {
  return kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

ParticleStore one_sphere() {
  ParticleStore p;
  p.add(1, {0, 0, 0}, kRadius, kDensity);
  return p;
}

// Runs an impact to its end.
std::unique_ptr<ImpactTest> run_impact(const Config& config, ParticleStore granule) {
  auto test = std::make_unique<ImpactTest>(config, std::move(granule));
  while (!test->advance(10000)) {
  }
  return test;
}

// A dry sphere dropped normally on the wall rebounds with the linear spring-dashpot's
// e = exp(-pi zeta / sqrt(1 - zeta^2)), zeta = gamma_n / (2 sqrt(k_n m)) (the wall: m* = m), and
// the normal dashpot took the energy it lost.
TEST(Impact, SingleSphereReboundsWithTheSpringDashpotsRestitution) {
  for (const double zeta : {0.1, 0.3, 0.6}) {
    Config config;
    config.liquid.volume_ratio = 0.0;
    config.contact.friction = 0.0;
    const double m = sphere_mass(kRadius);
    config.contact.gamma_n = 2.0 * zeta * std::sqrt(config.contact.k_n * m);
    // 314 steps a contact. The contact ends between two steps, an error of first order in dt:
    // at zeta = 0.6 it is -0.80 %, -0.58 % and -0.21 % at 157, 314 and 628 steps a contact.
    config.run.spring_safety = 0.01;
    config.run.dt_max = 1e-6;
    config.impact.velocity = 0.5;
    config.impact.output_every = 10;
    config.impact.quiet_time = 1e-6;
    const auto test = run_impact(config, one_sphere());
    const nlohmann::json s = test->summary_json();
    const double expected = std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta));
    EXPECT_NEAR(s["restitution"].get<double>(), expected, 1e-2 * expected) << "zeta " << zeta;
    const double e0 = 0.5 * m * 0.25;
    EXPECT_NEAR(s["energy_incident"].get<double>(), e0, 1e-12 * e0);
    EXPECT_NEAR(s["energy_dissipated_normal"].get<double>(), e0 * (1.0 - expected * expected),
                1e-3 * e0);
    EXPECT_LT(std::abs(s["energy_balance_error"].get<double>()), 1e-4);
    EXPECT_EQ(s["end"], "at_rest");
    EXPECT_EQ(s["fragments"], 1);
    EXPECT_EQ(s["capture_ratio"], 0.0);  // it flew off
  }
}

// Two spheres bonded at contact (h = 0, no overlap) and launched apart, undamped and
// frictionless, separate exactly when their relative kinetic energy mu v^2 / 2 exceeds the
// bridge's work of separation, integral_0^h_max kappa R e^(-h / lambda) dh
// = kappa R lambda (1 - e^(-h_max / lambda)) (eq. 2-4 for equal spheres: R = r, lambda =
// c_lambda sqrt(V_b / r), h_max = V_b^(1/3) at theta = 0).
TEST(Impact, BondedPairSeparatesWhenItsEnergyExceedsTheBridgesWork) {
  const double r = kRadius, volume = 1e-3 * r * r * r;
  const double kappa = 0.45, c_lambda = 0.9;
  const double h_max = std::cbrt(volume), lambda = c_lambda * std::sqrt(volume / r);
  const double work = kappa * r * lambda * (1.0 - std::exp(-h_max / lambda));
  const double m = sphere_mass(r), reduced = 0.5 * m;
  const double critical = std::sqrt(2.0 * work / reduced);  // relative speed
  for (const double factor : {0.99, 1.01}) {
    Config config;
    config.contact.gamma_n = config.contact.gamma_t = 0.0;
    config.contact.friction = 0.0;
    config.capillary.kappa = kappa;
    ContactParams params = ContactParams::from(config);
    ParticleStore p;
    p.add(1, {0, 0, 0}, r, kDensity);
    p.add(2, {2.0 * r, 0, 0}, r, kDensity);
    Simulation sim(std::move(p), params, 1e-10, Simulation::default_skin(p));
    LiquidParams liquid;
    liquid.total_volume = volume;
    sim.activate_liquid(liquid);
    ASSERT_EQ(sim.liquid()->counters(sim).bonds, 1u);
    const double v = 0.5 * factor * critical;
    sim.particles().set_velocity(0, {-v, 0, 0});
    sim.particles().set_velocity(1, {v, 0, 0});
    sim.prime_forces();
    // Long enough to reach h_max at the critical speed ten times over.
    const auto steps = static_cast<std::uint64_t>(10.0 * h_max / (critical * 0.5) / 1e-10);
    sim.run(steps);
    const bool held = sim.liquid()->counters(sim).bonds == 1;
    EXPECT_EQ(held, factor < 1.0) << "factor " << factor << " critical " << critical;
  }
}

Config wet_granule_config() {
  Config config;
  config.contact.damping = "capped";
  config.contact.friction = 0.4;
  config.capillary.kappa = 0.45;
  config.liquid.volume_ratio = 0.018;
  config.impact.output_every = 500;
  return config;
}

// A small wet granule: an fcc cluster of 108 spheres touching (no overlap), at rest.
ParticleStore small_granule() {
  return test::fcc_cluster(3, kRadius, 0.0, 0.0, 1);
}

// The energy budget closes on a wet granule that hits the wall, loses bonds and slides: the
// kinetic, elastic and dissipated energies and the work against the bridges add up to what there
// was at launch to 1e-3 of the incident energy (docs/model.md#energy-budget).
TEST(Impact, EnergyBudgetClosesOnAWetGranule) {
  Config config = wet_granule_config();
  config.impact.velocity = 6.0;
  config.impact.angle = 30.0;
  config.impact.duration_max = 3e-5;
  const auto test = run_impact(config, small_granule());
  const nlohmann::json s = test->summary_json();
  EXPECT_GT(s["bonds_broken_total"].get<int>(), 0);
  EXPECT_GT(s["energy_dissipated_normal"].get<double>(), 0.0);
  EXPECT_GT(s["energy_dissipated_tangential"].get<double>() +
                s["energy_dissipated_sliding"].get<double>(),
            0.0);
  EXPECT_LT(std::abs(s["energy_balance_error"].get<double>()), 1e-3);
  for (const ImpactRow& row : test->series())
    EXPECT_LT(std::abs(row.energy_balance_error), 1e-3) << "at t = " << row.time;
}

// A slow granule stays whole and keeps its bonds; a fast one flies apart.
TEST(Impact, SlowGranuleStaysWholeAndFastOneDisintegrates) {
  Config slow = wet_granule_config();
  slow.impact.velocity = 0.01;
  slow.impact.duration_max = 1e-4;
  const nlohmann::json a = run_impact(slow, small_granule())->summary_json();
  EXPECT_EQ(a["fragments"], 1);
  EXPECT_EQ(a["damage_ratio"], 0.0);
  EXPECT_EQ(a["regime"], "minor deformation");

  Config fast = wet_granule_config();
  fast.impact.velocity = 20.0;
  fast.impact.duration_max = 2e-5;
  const nlohmann::json b = run_impact(fast, small_granule())->summary_json();
  EXPECT_GT(b["fragments"].get<int>(), 20);
  EXPECT_GT(b["damage_ratio"].get<double>(), 0.5);
  EXPECT_LT(b["largest_fragment_mass_fraction"].get<double>(), 0.5);
  EXPECT_GT(b["expansion_max"].get<double>(), 1.0);
}

// One and two threads give the same bits, and so does a run stopped at a checkpoint and loaded
// again.
TEST(Impact, SameBitsOnAnyThreadCountAndAcrossACheckpoint) {
  Config config = wet_granule_config();
  config.impact.velocity = 3.0;
  config.impact.duration_max = 2e-5;
  const auto series_text = [](const ImpactTest& t) {
    std::string out;
    for (const ImpactRow& r : t.series())
      out += impact_series_line(r) + "\n";
    return out;
  };
  const auto summary_text = [](const ImpactTest& t) {
    nlohmann::json s = t.summary_json();
    s.erase("wall_seconds");
    s.erase("particle_steps_per_second");
    return s.dump();
  };
  omp_set_num_threads(1);
  const auto one = run_impact(config, small_granule());
  omp_set_num_threads(2);
  const auto two = run_impact(config, small_granule());
  omp_set_num_threads(1);
  EXPECT_EQ(series_text(*one), series_text(*two));
  EXPECT_EQ(summary_text(*one), summary_text(*two));
  EXPECT_EQ(one->fragments_csv(), two->fragments_csv());

  auto first = std::make_unique<ImpactTest>(config, small_granule());
  while (first->phase() == ImpactTest::Phase::relax)
    first->advance(1000);
  first->advance(7777);
  auto resumed = ImpactTest::load(first->save(), "test checkpoint");
  while (!resumed->advance(10000)) {
  }
  EXPECT_EQ(series_text(*one), series_text(*resumed));
  EXPECT_EQ(summary_text(*one), summary_text(*resumed));
  EXPECT_EQ(one->fragments_csv(), resumed->fragments_csv());
}

// The energies a scene holds, against the laws by hand: a sphere pressed into the wall by delta
// stores k_n delta^2 / 2; a bond at gap h holds -kappa R lambda (e^(-h/lambda) -
// e^(-h_max/lambda)).
TEST(Impact, StoredEnergiesMatchTheLawsByHand) {
  Config config;
  const ContactParams params = ContactParams::from(config);
  {
    ParticleStore p;
    const double delta = 1e-8;
    p.add(1, {0, 0, kRadius - delta}, kRadius, kDensity);
    Simulation sim(std::move(p), params, 1e-10, 1e-6);
    PlanarWall wall;
    wall.normal = {0, 0, 1};
    sim.add_wall(wall);
    EXPECT_NEAR(stored_energy(sim).elastic_normal, 0.5 * params.k_n * delta * delta,
                1e-9 * params.k_n * delta * delta);
  }
  {
    const double r = kRadius, volume = 1e-3 * r * r * r, h = 0.05 * r;
    ParticleStore p;
    p.add(1, {0, 0, 0}, r, kDensity);
    p.add(2, {2.0 * r + h, 0, 0}, r, kDensity);
    Simulation sim(std::move(p), params, 1e-10, 1e-6);
    LiquidParams liquid;
    liquid.total_volume = volume;
    sim.activate_liquid(liquid);
    ASSERT_EQ(sim.liquid()->counters(sim).bonds, 1u);
    const double lambda = params.laws[kLambdaPrefactor] * std::sqrt(volume / r);
    const double h_max = std::cbrt(volume);
    const double expected =
        -params.kappa * r * lambda * (std::exp(-h / lambda) - std::exp(-h_max / lambda));
    EXPECT_NEAR(capillary_potential(sim), expected, 1e-9 * std::abs(expected));
  }
}

// Bad input is refused by name before anything is written.
TEST(ImpactApp, RefusesBadInputByName) {
  const std::string dir = ::testing::TempDir() + "agglo_impact_app_bad";
  std::filesystem::remove_all(dir);
  const std::string granule = dir + "/one.xyzr";
  test::write_all(granule, "# id x y z radius\n1 0 0 0 5e-06\n");
  const struct {
    std::string args, names;
  } cases[] = {
      {"--set impact.velocity=-1", "impact.velocity"},
      {"--set impact.velocity=fast", "impact.velocity"},
      {"--set impact.angle=90", "impact.angle"},
      {"--set impact.spin=1", "impact.spin"},
      {"--set impact.wet_wall=true", "impact.wet_wall"},
  };
  for (const auto& c : cases) {
    const std::string out = dir + "/out";
    const test::AppResult r =
        test::run_app("impact", "--granule " + granule + " --out " + out + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.names), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out + "/run.json")) << c.args;
  }
  const test::AppResult missing =
      test::run_app("impact", "--granule " + dir + "/none.xyzr --out " + dir + "/out");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.xyzr"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace agglo
