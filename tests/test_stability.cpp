// The time-step check of docs/model.md#time-step-and-stability: its numbers, its refusals, and the
// criterion validated by experiment on a cluster (fcc, 500 spheres of 2 µm, 12 contacts each, 1 %
// overlap).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agglo/base/errors.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/measures/measure.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

// Table 1's dashpots as they are ("viscous"), whose limits these tests work out by hand.
ContactParams table1() {
  ContactParams c;
  c.damping_law = law_index<DampingLaws>(ViscousDamping::name);
  c.k_n = 1000.0;
  c.k_t = 800.0;
  c.gamma_n = c.gamma_t = 5e-5;
  c.friction = 0.4;
  c.kappa = 0.45;
  return c;
}

SizeClasses sizes(double size_ratio) {
  SizeClasses s;
  s.r_max = 5e-6;
  s.r_min = 5e-6 / size_ratio;
  s.density = 2600.0;
  s.wall_friction = 0.4;
  return s;
}

double mass(double r) {
  return 2600.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

TEST(StabilityLimits, NormalDampingLimitIsTwelveContactsOnTheSmallestSphere) {
  // The number below (3.6e-11 s) is for the normal dashpot alone: no tangential damping.
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;
  c.k_t = 100.0;
  SizeClasses s = sizes(5.0);
  s.wall_friction = 0.0;
  const StabilityLimits l = stability_limits(c, s);
  // The damping limit: dt < 2 m / (12 gamma) = 3.6e-11 s for the 2 µm spheres.
  EXPECT_NEAR(l.dt_damping, 2.0 * mass(1e-6) / (12 * 5e-5), 1e-15);
  EXPECT_NEAR(l.dt_damping, 3.63e-11, 0.01e-11);
  EXPECT_DOUBLE_EQ(l.radius_damping, 1e-6);
  EXPECT_EQ(l.contacts_damping, 12);
  // Spring: 0.1 sqrt(m*/k_n) for two 2 µm spheres, m* = 5.45e-15 kg (docs/model.md#worked-numbers).
  EXPECT_NEAR(l.dt_spring, 0.1 * std::sqrt(0.5 * mass(1e-6) / 1000.0), 1e-20);
}

TEST(StabilityLimits, WithoutTangentialForcesOnlyTheNormalChannelCounts) {
  // A frictionless compaction (packing.cpp): no contact carries a tangential force, so neither
  // the tangential dashpot (counted 3.5x) nor 3.5 k_t shortens the step, whatever k_t and
  // gamma_t are; the limits are those of the normal channel alone.
  ContactParams c = table1();
  SizeClasses s = sizes(5.0);
  s.tangential = false;
  const StabilityLimits l = stability_limits(c, s);
  EXPECT_NEAR(l.dt_damping, 2.0 * mass(1e-6) / (12 * 5e-5), 1e-22);  // 3.6e-11 s, as above
  EXPECT_EQ(l.stiffness_spring, 1000.0);
  EXPECT_NEAR(l.dt_spring, 0.1 * std::sqrt(0.5 * mass(1e-6) / 1000.0), 1e-22);
  // With the tangential channel: its dashpot 3.5x, its stiffness 3.5 k_t = 2800 N/m.
  s.tangential = true;
  const StabilityLimits t = stability_limits(c, s);
  EXPECT_NEAR(t.dt_damping, l.dt_damping / 3.5, 1e-22);
  EXPECT_EQ(t.stiffness_spring, 3.5 * 800.0);
}

TEST(StabilityLimits, CappedPerModeDoublesTheStepAtSizeRatioFive) {
  // "capped": the binding class is a 2 µm sphere against walls (m* = m, 12 contacts), its
  // tangential dashpot capped at 2 sqrt(k_n m*) and counted 3.5x (7.9e-11 s). "capped_per_mode"
  // caps that dashpot at 2 sqrt(k_t m*/3.5) instead: the limit grows by sqrt(3.5 k_n / k_t).
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("capped");
  const StabilityLimits capped = stability_limits(c, sizes(5.0));
  c.damping_law = law_index<DampingLaws>("capped_per_mode");
  const StabilityLimits per_mode = stability_limits(c, sizes(5.0));
  const double m = mass(1e-6), m_eff = m;
  EXPECT_NEAR(capped.dt_damping, 2.0 * m / (12 * 3.5 * 2.0 * std::sqrt(1000.0 * m_eff)), 1e-22);
  EXPECT_NEAR(capped.dt_damping, 7.9e-11, 0.05e-11);
  EXPECT_NEAR(per_mode.dt_damping, 2.0 * m / (12 * 3.5 * 2.0 * std::sqrt(800.0 * m_eff / 3.5)),
              1e-22);
  EXPECT_NEAR(per_mode.dt_damping / capped.dt_damping, std::sqrt(3.5 * 1000.0 / 800.0), 1e-9);
  EXPECT_DOUBLE_EQ(per_mode.radius_damping, 1e-6);
  // The step "auto" takes: 0.8 x 1.65e-10 s, just inside the spring limit 1.39e-10 s.
  const StabilityLimits chosen = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9);
  EXPECT_NEAR(chosen.dt, 0.8 * per_mode.dt_damping, 1e-22);
  EXPECT_LT(chosen.dt, chosen.dt_spring);
  EXPECT_FALSE(chosen.capped.empty());
}

TEST(StabilityLimits, TheStepDoesNotDependOnFriction) {
  // Every point of a friction sweep runs at the same step.
  ContactParams a = table1(), b = table1();
  a.friction = 0.0;
  b.friction = 1.0;
  for (double ratio : {1.0, 2.0, 5.0}) {
    const StabilityLimits la = stability_limits(a, sizes(ratio)),
                          lb = stability_limits(b, sizes(ratio));
    EXPECT_EQ(la.dt_damping, lb.dt_damping) << ratio;
    EXPECT_EQ(la.dt_spring, lb.dt_spring) << ratio;
  }
}

TEST(StabilityLimits, RoundTripThroughJson) {
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("capped");
  const StabilityLimits l = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9);
  ASSERT_FALSE(l.capped.empty());
  EXPECT_EQ(StabilityLimits::from_json(l.to_json()).to_json(), l.to_json());
}

TEST(StabilityLimits, TheTangentialDashpotCountsWithSpin) {
  const StabilityLimits l = stability_limits(table1(), sizes(1.0));
  // 12 contacts, tangential rate 3.5 gamma_t / m for a sphere of 10 µm.
  EXPECT_NEAR(l.dt_damping, 2.0 * mass(5e-6) / (12 * 3.5 * 5e-5), 1e-20);
  EXPECT_NEAR(l.dt_spring, 0.1 * std::sqrt(0.5 * mass(5e-6) / (3.5 * 800.0)), 1e-20);
}

TEST(TimeStep, Table1IsAcceptedAtSizeRatioOne) {
  const StabilityLimits l = choose_time_step(table1(), sizes(1.0), 1e-9, 1e-9);
  EXPECT_EQ(l.dt, 1e-9);
  ContactParams capped = table1();
  capped.damping_law = law_index<DampingLaws>("capped");
  const StabilityLimits a = choose_time_step(capped, sizes(1.0), std::nullopt, 1e-9);
  EXPECT_EQ(a.dt, 1e-9) << "Table 1's step holds where it is stable";
  EXPECT_TRUE(a.capped.empty()) << "Table 1's damping holds untouched at size ratio 1";
}

TEST(TimeStep, Table1ViscousAtSizeRatioFiveIsRefusedWithTheWayOut) {
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("viscous");
  try {
    choose_time_step(c, sizes(5.0), 1e-9, 1e-9);
    FAIL() << "an unstable step was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("run.dt"), std::string::npos) << m;
    EXPECT_NE(m.find("damping limit"), std::string::npos) << m;
    EXPECT_NE(m.find("radius 1 µm"), std::string::npos) << m;
    EXPECT_NE(m.find("\"capped\""), std::string::npos) << m;
    EXPECT_NE(m.find("\"auto\""), std::string::npos) << m;
    EXPECT_NE(m.find("compress.mass_scaling = \"damping\""), std::string::npos) << m;
  }
}

TEST(TimeStep, SpringLimitIsRefusedToo) {
  ContactParams c = table1();
  c.gamma_n = c.gamma_t = 0.0;
  EXPECT_THROW(choose_time_step(c, sizes(5.0), 1e-9, 1e-9), InputError);
}

TEST(TimeStep, CappedAutoAtSizeRatioFiveRunsAndStaysBounded) {
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("capped");
  const StabilityLimits l = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9);
  EXPECT_LT(l.dt, 1e-9);
  EXPECT_FALSE(l.capped.empty()) << "the small pairs are capped";
  // Every capped class is recorded with the damping it got, below Table 1's.
  for (const CappedPairClass& k : l.capped)
    EXPECT_LT(std::min(k.gamma_n, k.gamma_t), 5e-5);
  // A dense agitated mixture of 1..5 µm radii at that step.
  ParticleStore p = test::jittered_cluster(7, 1e-6, 5e-6, 0.02, 0.5, 3);
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, l.dt, skin);
  const double e0 = kinetic_energy(sim.particles());
  for (int k = 0; k < 10; ++k) {
    sim.run(300);
    const double e = kinetic_energy(sim.particles());
    ASSERT_TRUE(std::isfinite(e));
    ASSERT_LT(e, 10.0 * e0) << "after " << sim.steps_done() << " steps";
  }
}

// The largest rise of kinetic plus elastic energy over `steps` steps of `sim`, relative to the
// start; infinite once the blow-up guard stops it or the energy is no longer finite.
double worst_energy_growth(Simulation& sim, double k_n, std::uint64_t steps) {
  // Kinetic plus elastic energy: the 1 % overlaps store far more than the agitation brings.
  const auto energy = [&] {
    double elastic = 0;
    for (double h : sim.pair_forces().gap)
      elastic += h < 0 ? 0.5 * k_n * h * h : 0.0;
    return kinetic_energy(sim.particles()) + elastic;
  };
  const double e0 = energy();
  double worst = 0;
  for (std::uint64_t k = 0; k < steps; ++k) {
    try {
      sim.step();
    } catch (const DivergenceError&) {
      return INFINITY;  // the blow-up guard stopped it
    }
    const double e = energy();
    if (!std::isfinite(e)) return INFINITY;
    worst = std::max(worst, e / e0);
  }
  return worst;
}

// The experiment behind the damping limit: the fcc cluster of 2 µm spheres, gamma = 5e-5,
// frictionless.
double fcc_energy_growth(double dt_over_limit, std::uint64_t steps) {
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;  // frictionless: only the normal dashpot acts, as in the cluster experiment
  SizeClasses s = sizes(5.0);
  s.r_max = s.r_min;
  s.wall_friction = 0.0;
  const double limit = stability_limits(c, s).dt_damping;
  ParticleStore p = test::fcc_cluster(5, 1e-6, 0.01, 0.01, 11);  // 500 spheres
  EXPECT_EQ(p.size(), 500u);
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, dt_over_limit * limit, skin);
  return worst_energy_growth(sim, c.k_n, steps);
}

TEST(StabilityCriterion, JustInsideTheLimitTheClusterStaysBounded) {
  // Dissipative and stable: the energy never rises above where it started.
  EXPECT_LE(fcc_energy_growth(0.9, 3000), 1.0);
}

TEST(StabilityCriterion, AtTwiceTheLimitTheClusterDiverges) {
  // The dashpots create energy until the cluster blows itself apart (LAMMPS "loses" the atoms):
  // a dissipative system can never exceed its initial energy, this one multiplies it.
  EXPECT_GT(fcc_energy_growth(2.0, 3000), 10.0);
}

// The spring limit over run.spring_safety's range (0, 0.5]: the same fcc cluster without any
// dashpot (so the damping limit plays no part), at dt = c sqrt(m*/k). Velocity Verlet keeps an
// oscillator's energy bounded while omega dt < 2; the cluster's stiffest collective mode is about
// twice the pair's (omega dt ~ 2c), so every c of the range stays bounded and c = 2 diverges.
double undamped_energy_growth(double spring_safety, std::uint64_t steps) {
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_n = c.gamma_t = 0.0;
  SizeClasses s = sizes(5.0);
  s.r_max = s.r_min;
  s.tangential = false;
  const StabilityLimits l = stability_limits(c, s, spring_safety);
  EXPECT_EQ(l.spring_safety, spring_safety);
  EXPECT_DOUBLE_EQ(l.dt_spring, spring_safety * std::sqrt(0.5 * mass(1e-6) / c.k_n));
  ParticleStore p = test::fcc_cluster(5, 1e-6, 0.01, 0.01, 11);
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, l.dt_spring, skin);
  return worst_energy_growth(sim, c.k_n, steps);
}

TEST(StabilityCriterion, EverySpringSafetyOfTheRangeKeepsTheUndampedClusterBounded) {
  for (const double c : {0.05, 0.1, 0.2, 0.3, 0.5}) {
    SCOPED_TRACE(c);
    // Energy is conserved up to Verlet's bounded oscillation, a few per cent at c = 0.5.
    EXPECT_LE(undamped_energy_growth(c, 3000), 1.1);
  }
}

TEST(StabilityCriterion, FarBeyondTheSpringLimitTheUndampedClusterDiverges) {
  EXPECT_GT(undamped_energy_growth(2.0, 3000), 10.0);
}

// compress.mass_scaling = "damping": the factors against the limits worked out by hand.
TEST(MassScaling, OnlyTheSpheresWhoseDampingLimitIsBelowTheStepGetHeavier) {
  // The normal dashpot alone (frictionless, gamma_t = 0; Table 1's gamma_n on every pair, no
  // cap), size ratio 5. A sphere of radius r touched by spheres of radius q < r has at most
  // floor(12 (1 - cos 30°) / (1 - cos a)) of them, sin a = q / (r + q); the worst neighbour is the
  // smallest, 1 µm (at least as large: 12).
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;
  SizeClasses s = sizes(5.0);
  s.tangential = false;
  const auto contacts = [](double r, double q) {
    const double cos_a = std::sqrt(1.0 - (q / (r + q)) * (q / (r + q)));
    return std::floor(12.0 * (1.0 - std::sqrt(3.0) / 2.0) / (1.0 - cos_a));
  };
  EXPECT_EQ(contacts(2e-6, 1e-6), 28.0);
  EXPECT_EQ(contacts(5e-6, 1e-6), 114.0);
  const double gamma = 5e-5;
  const double limit_1 = 2.0 * mass(1e-6) / (12.0 * gamma);  // 3.6e-11 s, the normal dashpot's
  const double limit_2 = 2.0 * mass(2e-6) / (28.0 * gamma);
  const double limit_5 = 2.0 * mass(5e-6) / (114.0 * gamma);
  ParticleStore p;
  p.add(0, {0, 0, 0}, 1e-6, 2600.0);
  p.add(1, {1e-5, 0, 0}, 2e-6, 2600.0);
  p.add(2, {2e-5, 0, 0}, 5e-6, 2600.0);
  p.add(3, {3e-5, 0, 0}, 1e-6, 2600.0);
  const double dt = 4.0 * limit_1;
  StabilityLimits l = choose_time_step(c, s, dt, 1e-9, kDefaultSpringSafety, true);
  EXPECT_EQ(l.dt, dt) << "a step 4x the damping limit is accepted: the masses make it stable";
  EXPECT_THROW(choose_time_step(c, s, dt, 1e-9), InputError) << "and refused with real masses";
  const std::vector<double> scale = damping_mass_scales(c, s, p, dt, l);
  ASSERT_EQ(scale.size(), 4u);
  // dt <= 0.8 x (s m)'s limit, the margin of dt = "auto".
  EXPECT_NEAR(scale[0], dt / (0.8 * limit_1), 1e-12);  // 5
  EXPECT_NEAR(scale[0], 5.0, 1e-12);
  EXPECT_NEAR(scale[1], dt / (0.8 * limit_2), 1e-12);  // 1.46
  EXPECT_GT(scale[1], 1.0);
  EXPECT_GT(0.8 * limit_5, dt);
  EXPECT_EQ(scale[2], 1.0) << "the 10 µm sphere keeps its mass";
  EXPECT_EQ(scale[3], scale[0]);
  EXPECT_EQ(l.mass_scaled_particles, 3u);
  EXPECT_EQ(l.mass_scale_max, scale[0]);
  const double total = 2.0 * mass(1e-6) + mass(2e-6) + mass(5e-6);
  EXPECT_NEAR(l.mass_added_fraction,
              (2.0 * (scale[0] - 1.0) * mass(1e-6) + (scale[1] - 1.0) * mass(2e-6)) / total, 1e-12);
  // The record says so, and reads back; a real-mass record has no such fields (records written
  // before the key existed stay as they were).
  const nlohmann::json j = l.to_json();
  EXPECT_EQ(j.at("mass_scaling"), true);
  EXPECT_EQ(j.at("mass_scaled_particles"), 3);
  EXPECT_EQ(StabilityLimits::from_json(j).to_json(), j);
  EXPECT_FALSE(choose_time_step(c, s, std::nullopt, 1e-9).to_json().contains("mass_scaling"));
}

TEST(MassScaling, AutoTakesTheSpringLimitAtSizeRatioFive) {
  // The paper preset's dashpots: the damping limit (7.9e-11 s x 0.8) binds with real masses; with
  // mass scaling the step is the spring limit, 1.39e-10 s.
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("capped");
  const StabilityLimits real = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9);
  const StabilityLimits scaled =
      choose_time_step(c, sizes(5.0), std::nullopt, 1e-9, kDefaultSpringSafety, true);
  EXPECT_EQ(real.dt, 0.8 * real.dt_damping);
  EXPECT_EQ(scaled.dt, scaled.dt_spring);
  EXPECT_EQ(scaled.dt_damping, real.dt_damping) << "the limit is still recorded";
  EXPECT_NEAR(scaled.dt / real.dt, 2.2, 0.05);
  // At size ratio 1 nothing binds but dt_max: the same step, and no sphere gets heavier.
  const StabilityLimits one =
      choose_time_step(c, sizes(1.0), std::nullopt, 1e-9, kDefaultSpringSafety, true);
  StabilityLimits record = one;
  EXPECT_EQ(one.dt, choose_time_step(c, sizes(1.0), std::nullopt, 1e-9).dt);
  const ParticleStore p = test::fcc_cluster(2, 5e-6, 0.01, 0.0, 1);
  for (double f : damping_mass_scales(c, sizes(1.0), p, one.dt, record))
    EXPECT_EQ(f, 1.0);
  EXPECT_EQ(record.mass_scaled_particles, 0u);
}

// Kinetic energy with the masses the kicks use plus the elastic energy: what the scaled dynamics
// dissipates.
double scaled_energy(const Simulation& sim, double k_n) {
  const ParticleStore& p = sim.particles();
  double e = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s = sim.mass_scale().empty() ? 1.0 : sim.mass_scale()[i];
    e += 0.5 * s * (norm2(p.velocity(i)) * p.mass(i) + norm2(p.angular_velocity(i)) * p.inertia(i));
  }
  for (double h : sim.pair_forces().gap)
    e += h < 0 ? 0.5 * k_n * h * h : 0.0;
  return e;
}

// The cluster experiment's physics: 2 µm spheres, Table 1's gamma_n, frictionless, no tangential
// dashpot.
ContactParams worked_cluster_contact() {
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;
  return c;
}
SizeClasses worked_cluster_sizes() {
  SizeClasses s = sizes(5.0);
  s.r_max = s.r_min;
  s.wall_friction = 0.0;
  s.tangential = false;
  return s;
}

TEST(StabilityCriterion, MassScaledTheClusterStaysBoundedUpToTheSpringLimit) {
  // The fcc cluster (2 µm spheres, gamma = 5e-5, frictionless), which diverges at twice
  // its damping limit with real masses (AtTwiceTheLimitTheClusterDiverges): with the masses of
  // damping_mass_scales() it dissipates at 2x, 4x and 6x that limit (the real masses' spring
  // limit is 6.4x).
  const ContactParams c = worked_cluster_contact();
  const SizeClasses s = worked_cluster_sizes();
  StabilityLimits l = stability_limits(c, s);
  ASSERT_GT(l.dt_spring, 6.0 * l.dt_damping);
  for (const double factor : {2.0, 4.0, 6.0}) {
    SCOPED_TRACE(factor);
    ParticleStore p = test::fcc_cluster(5, 1e-6, 0.01, 0.01, 11);
    const std::vector<double> scale = damping_mass_scales(c, s, p, factor * l.dt_damping, l);
    EXPECT_NEAR(scale[0], factor / 0.8, 1e-12);
    const double skin = Simulation::default_skin(p);
    Simulation sim(std::move(p), c, factor * l.dt_damping, skin);
    sim.set_mass_scale(scale);
    const double e0 = scaled_energy(sim, c.k_n);
    double worst = 0;
    for (int k = 0; k < 3000; ++k) {
      ASSERT_NO_THROW(sim.step()) << "step " << k;
      worst = std::max(worst, scaled_energy(sim, c.k_n) / e0);
    }
    EXPECT_LE(worst, 1.0);
    EXPECT_LT(scaled_energy(sim, c.k_n), 0.9 * e0) << "and it does dissipate";
  }
}

// Kinetic plus elastic energy of `sim` (with the kicks' masses) over `steps` steps: the largest
// rise over the start, infinite once the run diverges.
double worst_scaled_energy_growth(Simulation& sim, double k_n, int steps) {
  const double e0 = scaled_energy(sim, k_n);
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    try {
      sim.step();
    } catch (const DivergenceError&) {
      return INFINITY;
    }
    const double e = scaled_energy(sim, k_n);
    if (!std::isfinite(e)) return INFINITY;
    worst = std::max(worst, e / e0);
  }
  return worst;
}

TEST(StabilityCriterion, MassScaledLightSpheresBesideRealMassHeavyOnesStayBounded) {
  // The fcc cluster (2 µm spheres, gamma = 5e-5, frictionless, 12 contacts each) with every
  // other sphere eight times as dense, at 4x the damping limit of the light ones: the light ones
  // are scaled (5x), the heavy ones keep their real mass (4 / (0.8 x 8) < 1), side by side.
  const ContactParams c = worked_cluster_contact();
  const SizeClasses s = worked_cluster_sizes();
  StabilityLimits l = stability_limits(c, s);
  const double dt = 4.0 * l.dt_damping;
  const auto cluster = [] {
    ParticleStore p = test::fcc_cluster(5, 1e-6, 0.01, 0.01, 11);
    for (std::size_t i = 1; i < p.size(); i += 2) {
      p.inv_mass[i] /= 8.0;
      p.inv_inertia[i] /= 8.0;
    }
    return p;
  };
  ParticleStore p = cluster();
  const std::vector<double> scale = damping_mass_scales(c, s, p, dt, l);
  for (std::size_t i = 0; i < scale.size(); ++i)
    ASSERT_NEAR(scale[i], i % 2 == 0 ? 5.0 : 1.0, 1e-12) << i;
  const double skin = Simulation::default_skin(p);
  Simulation scaled(std::move(p), c, dt, skin);
  scaled.set_mass_scale(scale);
  EXPECT_LE(worst_scaled_energy_growth(scaled, c.k_n, 3000), 1.0 + 1e-9);
  // The same step with real masses creates energy until the cluster flies apart.
  Simulation real(cluster(), c, dt, skin);
  EXPECT_GT(worst_scaled_energy_growth(real, c.k_n, 3000), 10.0);
}

TEST(MassScaling, TheSimulationRefusesFactorsItCannotUse) {
  ParticleStore p = test::fcc_cluster(1, 1e-6, 0.01, 0.0, 1);
  Simulation sim(p, table1(), 1e-11, Simulation::default_skin(p));
  EXPECT_THROW(sim.set_mass_scale({1.0, 2.0}), std::invalid_argument) << "one per particle";
  EXPECT_THROW(sim.set_mass_scale({1.0, 0.5, 1.0, 1.0}), std::invalid_argument) << ">= 1";
  sim.set_mass_scale({1.0, 2.0, 1.0, 1.0});
  EXPECT_EQ(sim.mass_scale()[1], 2.0);
  sim.step();
  EXPECT_THROW(sim.set_mass_scale({}), std::logic_error) << "before the first step only";
}

TEST(TimeStep, SpringSafetySetsTheSpringLimitAndItsRefusal) {
  ContactParams c = table1();
  c.damping_law = law_index<DampingLaws>("capped");
  c.laws.set(kDampingRatio, 0.2);  // the damping limit far away: the spring limit binds
  const StabilityLimits a = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9, 0.1);
  const StabilityLimits b = choose_time_step(c, sizes(5.0), std::nullopt, 1e-9, 0.2);
  EXPECT_EQ(a.dt, a.dt_spring);
  EXPECT_DOUBLE_EQ(b.dt_spring, 2.0 * a.dt_spring);
  EXPECT_EQ(b.to_json().at("dt_limit_spring_safety"), 0.2);
  EXPECT_EQ(StabilityLimits::from_json(b.to_json()).spring_safety, 0.2);
  // A record written before the key existed reads as the default.
  nlohmann::json old = a.to_json();
  old.erase("dt_limit_spring_safety");
  EXPECT_EQ(StabilityLimits::from_json(old).spring_safety, 0.1);
  // A requested step between the two limits passes under 0.2 and is refused under 0.1, naming
  // the key.
  const double dt = 1.5 * a.dt_spring;
  EXPECT_NO_THROW(choose_time_step(c, sizes(5.0), dt, 1e-9, 0.2));
  try {
    choose_time_step(c, sizes(5.0), dt, 1e-9, 0.1);
    ADD_FAILURE() << "not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.spring_safety"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agglo
