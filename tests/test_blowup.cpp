// The blow-up guard: a particle that moves farther than the skin in one step, or goes non-finite,
// stops the run at that step with a message naming the step, the particle and the likely cause.
#include <gtest/gtest.h>

#include <cmath>

#include "agglo/engine/stepper.hpp"

namespace agglo {
namespace {

// Table 1 without friction (these tests were written when that was ContactParams{}).
ContactParams frictionless() {
  ContactParams c;
  c.friction = 0.0;
  return c;
}

Simulation pair_of_spheres() {
  ParticleStore p;
  p.add(10, {0, 0, 0}, 5e-6, 2600);
  p.add(11, {10.5e-6, 0, 0}, 5e-6, 2600);
  return Simulation(std::move(p), frictionless(), 1e-9, 1e-6);
}

TEST(BlowUpGuard, AStepLongerThanTheSkinStopsTheRun) {
  Simulation sim = pair_of_spheres();
  sim.run(3);
  sim.particles().set_velocity(1, {2000.0, 0, 0});  // 2 µm per step, skin 1 µm
  try {
    sim.step();
    FAIL() << "no divergence reported";
  } catch (const DivergenceError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.particle(), 1u);
    EXPECT_NE(m.find("step 4"), std::string::npos) << m;
    EXPECT_NE(m.find("particle 11"), std::string::npos) << m;
    EXPECT_NE(m.find("time step"), std::string::npos) << m;
  }
}

TEST(BlowUpGuard, NonFiniteVelocityStopsTheRun) {
  Simulation sim = pair_of_spheres();
  sim.particles().set_velocity(0, {NAN, 0, 0});
  try {
    sim.step();
    FAIL() << "no divergence reported";
  } catch (const DivergenceError& e) {
    EXPECT_EQ(e.particle(), 0u);
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

TEST(BlowUpGuard, AQuietRunIsNeverStopped) {
  Simulation sim = pair_of_spheres();
  sim.particles().set_velocity(1, {-0.5, 0, 0});  // a real collision, 0.5 nm per step
  EXPECT_NO_THROW(sim.run(20000));
}

}  // namespace
}  // namespace agglo
