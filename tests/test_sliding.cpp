// A sphere on a plane, loaded by a tilted body force: the classic stick/slip problem with an exact
// answer. Pushed at its centre by F_x while pressed by F_z, a sphere with no rolling resistance
// rolls without slipping while (2/7) F_x <= mu F_z, with friction (2/7) F_x and acceleration (5/7)
// F_x/m; beyond that it slides, with friction mu F_z and acceleration (F_x - mu F_z)/m.
#include <gtest/gtest.h>

#include <cmath>

#include "agglo/engine/particles.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

constexpr double kRadius = 5e-6, kDensity = 2600.0, kMu = 0.4, kGz = 2e4;  // m, kg/m3, -, m/s2

struct Scene {
  std::unique_ptr<Simulation> sim;
  double mass;
};

Scene sphere_on_plane(double gx) {
  ContactParams c;
  c.k_n = 1000.0;
  c.k_t = 800.0;
  c.damping_law = law_index<DampingLaws>("ratio");
  c.laws.set(kDampingRatio, 0.7);
  c.friction = kMu;
  ParticleStore p;
  const double m = sphere_mass(kRadius, kDensity);
  // Start at the static overlap m g / k_n, so the load is on from the first step.
  p.add(0, {0, 0, kRadius - m * kGz / c.k_n}, kRadius, kDensity);
  const double dt = 0.02 * std::sqrt(m / c.k_n);
  Scene s{std::make_unique<Simulation>(std::move(p), c, dt, 0.1 * kRadius), m};
  PlanarWall floor;
  floor.name = "floor";
  floor.normal = {0, 0, 1};
  floor.friction = kMu;
  s.sim->add_wall(floor);
  s.sim->set_gravity({gx, 0, -kGz});
  return s;
}

// Kinetic + normal elastic + gravitational energy (J). The tangential spring is left out: after a
// Coulomb reset (docs/model.md#contact-forces) it holds -(f_t + gamma_t v_t)/k_t, which is not
// stored elastic energy. What a Coulomb-limited spring can really store is at most
// (mu f_n)^2 / (2 k_t).
double mechanical_energy(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const double m = p.mass(0), inertia = p.inertia(0);
  const double h = sim.walls()[0].gap(p.position(0), p.radius[0]);
  return 0.5 * m * norm2(p.velocity(0)) + 0.5 * inertia * norm2(p.angular_velocity(0)) +
         (h < 0 ? 0.5 * sim.params().k_n * h * h : 0.0) - m * dot(sim.gravity(), p.position(0));
}

TEST(SphereOnPlane, SticksAndRollsBelowTheThreshold) {
  const double gx = 0.5 * (7.0 / 2.0) * kMu * kGz;  // half the force that makes it slip
  Scene s = sphere_on_plane(gx);
  Simulation& sim = *s.sim;
  sim.run(2000);  // let the contact settle into rolling
  const double v0 = sim.particles().vx[0];
  const double t0 = sim.time();
  const int steps = 20000;
  double friction_sum = 0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    friction_sum += sim.walls()[0].force.x;  // force on the wall = -(force on the sphere)
    // No slip: the contact point moves with the plane, far slower than the sphere.
    const ParticleStore& p = sim.particles();
    const double slip = p.vx[0] - kRadius * p.wy[0];
    ASSERT_LT(std::abs(slip), 1e-3 * std::abs(p.vx[0]) + 1e-9) << "step " << k;
  }
  const double a = (sim.particles().vx[0] - v0) / (sim.time() - t0);
  EXPECT_NEAR(a, 5.0 / 7.0 * gx, 0.01 * 5.0 / 7.0 * gx);
  // The plane holds the sphere back with (2/7) m g_x: the sphere pushes it forward by that much.
  EXPECT_NEAR(friction_sum / steps, 2.0 / 7.0 * s.mass * gx, 0.01 * 2.0 / 7.0 * s.mass * gx);
  EXPECT_EQ(sim.wall_contacts()[0].spring_x.size(), 1u);
}

TEST(SphereOnPlane, SlidesAtTheCoulombLimitAboveTheThreshold) {
  const double gx = 2.0 * (7.0 / 2.0) * kMu * kGz;  // twice the force that makes it slip
  Scene s = sphere_on_plane(gx);
  Simulation& sim = *s.sim;
  sim.run(500);
  const double v0 = sim.particles().vx[0];
  const double t0 = sim.time();
  const ContactParams& c = sim.params();
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    const ParticleStore& p = sim.particles();
    const double h = sim.walls()[0].gap(p.position(0), kRadius);
    ASSERT_LT(h, 0.0);
    // f_e + f_d exactly as the kernel has them: the normal part of the wall's load.
    const Vec3 f = sim.walls()[0].force;
    const double normal = -f.z;  // the wall's normal is +z; the sphere pushes it down
    const double elastic = -c.k_n * h;
    EXPECT_GT(normal, 0.0);
    EXPECT_NEAR(std::hypot(f.x, f.y), kMu * normal, 1e-9 * kMu * normal) << "step " << k;
    EXPECT_NEAR(normal, elastic, 0.05 * elastic);
  }
  const double a = (sim.particles().vx[0] - v0) / (sim.time() - t0);
  EXPECT_NEAR(a, gx - kMu * kGz, 0.01 * (gx - kMu * kGz));
}

TEST(SphereOnPlane, FrictionDissipatesAndNeverCreatesEnergy) {
  // A sphere launched sliding with no push: friction spins it up until it rolls at 5/7 of its
  // launch speed, losing 2/7 of its kinetic energy.
  Scene s = sphere_on_plane(0.0);
  Simulation& sim = *s.sim;
  sim.run(500);
  const double v0 = 0.02;
  sim.particles().set_velocity(0, {v0, 0, sim.particles().vz[0]});
  const double kinetic0 = 0.5 * s.mass * v0 * v0;
  const double e0 = mechanical_energy(sim);
  const double spring_bound = std::pow(kMu * s.mass * kGz, 2) / (2.0 * sim.params().k_t);
  double lowest = e0;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    const double e = mechanical_energy(sim);
    // Never above the lowest energy so far by more than the tangential spring could give back.
    ASSERT_LE(e, lowest + spring_bound + 1e-12 * kinetic0) << "energy created at step " << k;
    lowest = std::min(lowest, e);
  }
  // Rolling at 5/7 of the launch speed keeps 5/7 of the kinetic energy: 2/7 went into friction.
  EXPECT_NEAR(e0 - mechanical_energy(sim), 2.0 / 7.0 * kinetic0, 0.02 * kinetic0);
  const ParticleStore& p = sim.particles();
  EXPECT_NEAR(p.vx[0], 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(p.wy[0] * kRadius, 5.0 / 7.0 * v0, 0.01 * v0);
}

}  // namespace
}  // namespace agglo
