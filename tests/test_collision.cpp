// Two-sphere head-on collisions with the linear spring-dashpot against the damped oscillator:
// restitution e = exp(-pi zeta / sqrt(1 - zeta^2)) and duration t_c = pi / omega_d.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "agglo/engine/particles.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

struct CollisionResult {
  double restitution;
  double duration;
};

CollisionResult collide(double zeta, double r_i, double r_j) {
  const double density = 2600.0, k_n = 1000.0, v0 = 0.05;
  ParticleStore p;
  p.add(0, {0, 0, 0}, r_i, density);
  p.add(1, {r_i + r_j + 0.002 * r_j, 0, 0}, r_j, density);
  p.set_velocity(0, {+v0 / 2, 0, 0});
  p.set_velocity(1, {-v0 / 2, 0, 0});
  const double m_eff = 1.0 / (p.inv_mass[0] + p.inv_mass[1]);
  const double omega0 = std::sqrt(k_n / m_eff);
  const double t_c = std::numbers::pi / (omega0 * std::sqrt(1 - zeta * zeta));

  ContactParams c;
  c.k_n = k_n;
  c.k_t = 800.0;
  c.friction = 0.5;  // head-on: no tangential motion, friction must not matter
  c.damping_law = law_index<DampingLaws>("ratio");
  c.laws.set(kDampingRatio, zeta);
  const double dt = t_c / 8000.0;
  Simulation sim(std::move(p), c, dt, 0.1 * r_j);

  const auto gap = [&] {
    const ParticleStore& q = sim.particles();
    return q.x[1] - q.x[0] - r_i - r_j;
  };
  std::uint64_t first = 0, last = 0;
  for (std::uint64_t s = 1; s < 20000000; ++s) {
    sim.step();
    const bool touching = gap() < 0.0;
    if (touching && first == 0) first = s;
    if (touching) last = s;
    if (first != 0 && !touching && s > last + 10) break;
  }
  const ParticleStore& q = sim.particles();
  const double v_out = q.vx[1] - q.vx[0];
  return {v_out / v0, static_cast<double>(last - first + 1) * dt};
}

class HeadOnCollision : public ::testing::TestWithParam<double> {};

TEST_P(HeadOnCollision, RestitutionAndDurationMatchTheDampedOscillator) {
  const double zeta = GetParam();
  for (double r_j : {5e-6, 2.5e-6, 1e-6}) {
    const double r_i = 5e-6;
    const CollisionResult r = collide(zeta, r_i, r_j);
    const double e = std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta));
    const double m_i = 2600.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(r_i, 3);
    const double m_j = 2600.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(r_j, 3);
    const double m_eff = m_i * m_j / (m_i + m_j);
    const double t_c = std::numbers::pi / (std::sqrt(1000.0 / m_eff) * std::sqrt(1 - zeta * zeta));
    EXPECT_NEAR(r.restitution, e, 0.01 * e) << "zeta " << zeta << " r_j " << r_j;
    EXPECT_NEAR(r.duration, t_c, 0.01 * t_c) << "zeta " << zeta << " r_j " << r_j;
  }
}

INSTANTIATE_TEST_SUITE_P(DampingRatios, HeadOnCollision, ::testing::Values(0.05, 0.2, 0.5, 0.8));

TEST(HeadOnCollision, UndampedCollisionIsElastic) {
  const CollisionResult r = collide(0.0, 5e-6, 5e-6);
  EXPECT_NEAR(r.restitution, 1.0, 1e-3);
}

}  // namespace
}  // namespace agglo
