// Hertz's normal force and Mindlin's tangential stiffness
// (docs/model.md#other-laws-beside-the-papers), against numbers worked out apart from the code: the
// formulas at chosen overlaps (30-digit mpmath values), the undamped head-on impact of Hertz theory
// (maximum overlap and duration, between two spheres and against a wall), the spring limit of the
// step by hand, and the restitution of a damped impact below one.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agglo/engine/particles.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

// Glass, the keys' defaults: E = 70 GPa, nu = 0.25, so E* = E / (2 (1 - nu^2)) = 3.7333e10 Pa and
// G* = E / (4 (2 - nu)(1 + nu)) = 8e9 Pa.
ContactParams hertz_mindlin() {
  ContactParams c;
  c.normal_law = law_index<NormalLaws>("hertz");
  c.tangential_law = law_index<TangentialLaws>("mindlin");
  c.damping_law = law_index<DampingLaws>("viscous");
  c.laws.set(kYoungsModulus, 7e10);
  c.laws.set(kPoissonRatio, 0.25);
  return c;
}

TEST(HertzMindlin, MatchTheirFormulasAtChosenOverlaps) {
  ASSERT_LT(hertz_mindlin().normal_law, std::tuple_size_v<NormalLaws>);
  ASSERT_LT(hertz_mindlin().tangential_law, std::tuple_size_v<TangentialLaws>);
  // f_e = (4/3) E* sqrt(R* d) d and k_t = 8 G* sqrt(R* d), evaluated with mpmath at 30 digits.
  struct Row {
    double r_i, r_j, depth, elastic, k_t;
  };
  const Row rows[] = {
      {5e-6, 5e-6, 1e-9, 2.4888888888888889907e-6, 3200.0000000000001309},
      {5e-6, 5e-6, 2e-8, 0.00022261298975997907221, 14310.835055998654642},
      {5e-6, 1e-6, 1e-9, 1.4369606699830685521e-6, 1847.5208614068024242},
      {5e-6, 1e-6, 2e-8, 0.00012852566956303131435, 8262.3644719091559223},
      // A wall: R* = R.
      {5e-6, INFINITY, 1e-9, 3.5198204219063700432e-6, 4525.4833995939043413},
      {5e-6, INFINITY, 2e-8, 0.00031482230927898533304, 20238.577025077628553},
  };
  const ContactParams c = hertz_mindlin();
  for (const Row& row : rows) {
    const double r_eff = std::isinf(row.r_j) ? row.r_i : effective_radius(row.r_i, row.r_j);
    const ContactForceOfLaws f = contact_force<HertzNormal, MindlinTangential>(
        c, HertzNormal::constant(c, r_eff), MindlinTangential::constant(c, r_eff), -row.depth);
    EXPECT_NEAR(f.elastic, row.elastic, 1e-13 * row.elastic) << row.r_j << " " << row.depth;
    EXPECT_NEAR(f.stiffness, row.k_t, 1e-13 * row.k_t) << row.r_j << " " << row.depth;
    // The stiffness the step's limit takes: d f_e / d depth = 2 E* a.
    EXPECT_NEAR(HertzNormal::stiffness(c, r_eff, row.depth), 1.5 * row.elastic / row.depth,
                1e-13 * row.elastic / row.depth);
  }
  // The paper's springs, through the same interface.
  const ContactForceOfLaws linear =
      contact_force<LinearNormal, LinearTangential>(ContactParams{}, 0.0, 0.0, -2e-9);
  EXPECT_DOUBLE_EQ(linear.elastic, 1000.0 * 2e-9);
  EXPECT_DOUBLE_EQ(linear.stiffness, 800.0);
}

struct Impact {
  double max_overlap;  // (m)
  double duration;     // (s)
  double speed_ratio;  // rebound speed over impact speed
};

// A sphere of radius 5 µm hits another one (or a wall, `wall`) head-on at relative speed v0 =
// 0.05 m/s; dt is 1/4000 of Hertz's contact time `t_c`.
Impact impact(bool wall, double gamma, double t_c) {
  const double r = 5e-6, density = 2600.0, v0 = 0.05;
  ContactParams c = hertz_mindlin();
  c.gamma_n = c.gamma_t = gamma;
  c.friction = 0.5;  // head-on: no tangential motion, friction must not matter
  ParticleStore p;
  if (wall) {
    p.add(0, {r + 1e-9, 0, 0}, r, density);
    p.set_velocity(0, {-v0, 0, 0});
  } else {
    p.add(0, {0, 0, 0}, r, density);
    p.add(1, {2 * r + 1e-9, 0, 0}, r, density);
    p.set_velocity(0, {+v0 / 2, 0, 0});
    p.set_velocity(1, {-v0 / 2, 0, 0});
  }
  const double dt = t_c / 4000.0;
  Simulation sim(std::move(p), c, dt, 0.1 * r);
  if (wall) {
    PlanarWall w;
    w.name = "wall";
    w.normal = {1, 0, 0};
    sim.add_wall(w);
  }
  const auto gap = [&] {
    const ParticleStore& q = sim.particles();
    return wall ? q.x[0] - r : q.x[1] - q.x[0] - 2 * r;
  };
  std::uint64_t first = 0, last = 0;
  double deepest = 0.0;
  for (std::uint64_t s = 1; s < 100000; ++s) {
    sim.step();
    const double h = gap();
    if (h < 0.0 && first == 0) first = s;
    if (h < 0.0) last = s;
    deepest = std::max(deepest, -h);
    if (first != 0 && !(h < 0.0) && s > last + 10) break;
  }
  const ParticleStore& q = sim.particles();
  const double v_out = wall ? q.vx[0] : q.vx[1] - q.vx[0];
  return {deepest, static_cast<double>(last - first + 1) * dt, v_out / v0};
}

TEST(HertzMindlin, UndampedImpactMatchesHertzTheory) {
  // delta_max = (15 m* v0^2 / (16 E* sqrt(R*)))^(2/5) and t_c = 2.94328 delta_max / v0, where
  // 2.94328 = 2 int_0^1 dx / sqrt(1 - x^(5/2)); mpmath values for m = 2600 kg/m^3 (4/3) pi R^3:
  // between two spheres m* = m/2, R* = R/2; against a wall m* = m, R* = R.
  struct Case {
    bool wall;
    double max_overlap, duration;
  };
  for (const Case& k : {Case{false, 9.39105956047029e-10, 5.5280945117695e-8},
                        Case{true, 1.07874946687914e-9, 6.35011307193776e-8}}) {
    const Impact i = impact(k.wall, 0.0, k.duration);
    SCOPED_TRACE(k.wall ? "against a wall" : "two spheres");
    EXPECT_NEAR(i.max_overlap, k.max_overlap, 1e-4 * k.max_overlap);
    EXPECT_NEAR(i.duration, k.duration, 1e-3 * k.duration);
    EXPECT_NEAR(i.speed_ratio, 1.0, 1e-5) << "an undamped impact is elastic";
  }
}

TEST(HertzMindlin, ADampedImpactLosesMoreTheMoreItIsDamped) {
  const double t_c = 5.5280945117695e-8;
  const double light = impact(false, 1e-6, t_c).speed_ratio;
  const double heavy = impact(false, 5e-6, t_c).speed_ratio;
  EXPECT_LT(light, 1.0);
  EXPECT_GT(light, heavy);
  EXPECT_GT(heavy, 0.0);
}

TEST(HertzMindlin, TheSpringLimitTakesTheStiffnessAtOnePercentOverlap) {
  ContactParams c = hertz_mindlin();
  const SizeClasses s{1e-6, 5e-6, 2600.0, 0.0, true};
  const StabilityLimits l = stability_limits(c, s);
  // Two 1 µm spheres: R* = 0.5 µm, depth 5 nm, a = sqrt(R* depth) = 5e-8 m; the normal stiffness
  // 2 E* a = 3733 N/m, Mindlin's 8 G* a = 3200 N/m counted 3.5x with spin: 11200 N/m.
  const double a = std::sqrt(0.5e-6 * 0.01 * 0.5e-6);
  const double k_n = 2.0 * 7e10 / (2.0 * (1.0 - 0.0625)) * a;
  const double k_t = 8.0 * 7e10 / (4.0 * 1.75 * 1.25) * a;
  EXPECT_NEAR(k_n, 3733.33, 0.01);
  EXPECT_NEAR(l.stiffness_spring, 3.5 * k_t, 1e-9 * k_t);
  const double m_eff = 0.5 * sphere_mass(1e-6, 2600.0);
  EXPECT_NEAR(l.dt_spring, 0.1 * std::sqrt(m_eff / (3.5 * k_t)), 1e-22);
  // Without tangential forces the normal stiffness alone.
  const SizeClasses frictionless{1e-6, 5e-6, 2600.0, 0.0, false};
  EXPECT_NEAR(stability_limits(c, frictionless).stiffness_spring, k_n, 1e-9 * k_n);
}

TEST(HertzMindlin, CappedDashpotsTakeTheStiffnessAtOnePercentOverlap) {
  ContactParams c = hertz_mindlin();
  c.damping_law = law_index<DampingLaws>("capped");
  c.laws.set(kDampingRatio, 1.0);
  // Two 1 µm spheres: 2 E* a = 3733 N/m at a = 5e-8 m, so the cap 2 sqrt(k m*) is below
  // Table 1's 5e-5 N s/m; Mindlin's 8 G* a = 3200 N/m caps the tangential dashpot under
  // "capped_per_mode" at 2 sqrt(k_t m* / 3.5).
  const double m_eff = 0.5 * sphere_mass(1e-6, 2600.0);
  const double a = std::sqrt(0.5e-6 * 0.01 * 0.5e-6);
  const double k_n = 2.0 * 7e10 / (2.0 * (1.0 - 0.0625)) * a;
  const double k_t = 8.0 * 7e10 / (4.0 * 1.75 * 1.25) * a;
  const Dashpots capped = contact_dashpots<HertzNormal, MindlinTangential>(c, 0.5e-6, m_eff);
  EXPECT_NEAR(capped.normal, 2.0 * std::sqrt(k_n * m_eff), 1e-12 * capped.normal);
  EXPECT_NEAR(capped.tangential, capped.normal, 1e-12 * capped.normal);
  EXPECT_LT(capped.normal, 5e-5);
  c.damping_law = law_index<DampingLaws>("capped_per_mode");
  const Dashpots per_mode = contact_dashpots<HertzNormal, MindlinTangential>(c, 0.5e-6, m_eff);
  EXPECT_NEAR(per_mode.tangential, 2.0 * std::sqrt(k_t * m_eff / 3.5), 1e-12 * per_mode.tangential);
  // Viscous: Table 1's gamma whatever the laws.
  c.damping_law = law_index<DampingLaws>("viscous");
  const Dashpots viscous = contact_dashpots<HertzNormal, MindlinTangential>(c, 0.5e-6, m_eff);
  EXPECT_EQ(viscous.normal, 5e-5);
  // The step's damping limit sees the capped dashpots: longer than Table 1's on the 1 µm sphere
  // (12 contacts), and no longer than its contacts with equal spheres allow (larger partners and
  // walls, a larger m* and R*, are capped higher).
  c.damping_law = law_index<DampingLaws>("capped");
  const SizeClasses s{1e-6, 5e-6, 2600.0, 0.0, false};
  const double m = sphere_mass(1e-6, 2600.0);
  const double limit = stability_limits(c, s).dt_damping;
  EXPECT_GT(limit, 2.0 * m / (12 * 5e-5));
  EXPECT_LE(limit, 2.0 * m / (12 * capped.normal) * (1 + 1e-12));
}

// A sphere pressed into a wall and moving into it: the wall's force at set-up is Hertz's plus a
// dashpot of 2 zeta sqrt(k m) (damping = "ratio"), k Hertz's stiffness at 1 % of R* = r, m* = m,
// worked out here by hand: the walls take their dashpots from the laws as the pairs do.
TEST(HertzMindlin, AWallTakesTheLawsDashpot) {
  const double r = 5e-6, density = 2600.0, depth = 2e-9, v = 0.01;
  ContactParams c = hertz_mindlin();
  c.damping_law = law_index<DampingLaws>("ratio");
  c.laws.set(kDampingRatio, 0.3);
  ParticleStore p;
  p.add(0, {0, 0, r - depth}, r, density);
  p.set_velocity(0, {0, 0, -v});
  const double m = p.mass(0);
  Simulation sim(std::move(p), c, 1e-12, 0.1 * r);
  PlanarWall floor;
  floor.name = "floor";
  floor.normal = {0, 0, 1};
  sim.add_wall(floor);
  const double e_star = 7e10 / (2.0 * (1.0 - 0.0625));
  const double elastic = 4.0 / 3.0 * e_star * std::sqrt(r * depth) * depth;
  const double k = 2.0 * e_star * std::sqrt(r * 0.01 * r);
  const double gamma = 2.0 * 0.3 * std::sqrt(k * m);
  // v_n of the wall relative to the sphere, along the normal from the sphere to the wall (-z),
  // is -v: the dashpot pushes the sphere up by gamma v.
  EXPECT_NEAR(sim.particles().fz[0], elastic + gamma * v, 1e-10 * (elastic + gamma * v));
  EXPECT_GT(gamma * v, 0.05 * elastic) << "the dashpot must show in the force";
}

}  // namespace
}  // namespace agglo
