// The time-step check of SPEC §2: its numbers, its refusals, and the criterion validated by
// experiment on the cluster SPEC describes (fcc, 500 spheres of 2 µm, 12 contacts each, 1 %
// overlap).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agglo/errors.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/measure.hpp"
#include "agglo/stability.hpp"
#include "agglo/stepper.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

ContactParams table1() {
  ContactParams c;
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
  // SPEC's number is for the normal dashpot alone: no tangential damping.
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;
  c.k_t = 100.0;
  SizeClasses s = sizes(5.0);
  s.wall_friction = 0.0;
  const StabilityLimits l = stability_limits(c, s);
  // SPEC §2: dt < 2 m / (12 gamma) = 3.6e-11 s for the 2 µm spheres.
  EXPECT_NEAR(l.dt_damping, 2.0 * mass(1e-6) / (12 * 5e-5), 1e-15);
  EXPECT_NEAR(l.dt_damping, 3.63e-11, 0.01e-11);
  EXPECT_DOUBLE_EQ(l.radius_damping, 1e-6);
  EXPECT_EQ(l.contacts_damping, 12);
  // Spring: 0.1 sqrt(m*/k_n) for two 2 µm spheres, m* = 5.45e-15 kg (SPEC §8).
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
  EXPECT_NEAR(l.dt_damping, 2.0 * mass(1e-6) / (12 * 5e-5), 1e-22);  // 3.6e-11 s (SPEC §2)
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

// SPEC §2's experiment: the fcc cluster of 2 µm spheres, gamma = 5e-5, frictionless.
double fcc_energy_growth(double dt_over_limit, std::uint64_t steps) {
  ContactParams c = table1();
  c.friction = 0.0;
  c.gamma_t = 0.0;  // frictionless: only the normal dashpot acts, as in SPEC's experiment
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
