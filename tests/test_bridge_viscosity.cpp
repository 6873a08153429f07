// The bridges' lubrication force (laws/bridge_viscosity.hpp, docs/model.md#capillary-bridges):
// its constants against the equal-sphere form there, two bonded spheres closing freely against the
// analytic solution of their approach, and its dashpot in the damping limit.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "agglo/engine/particles.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(BridgeViscosity, EqualSpheresGiveThreeHalvesPiEtaRSquaredOverH) {
  const double eta = 1e-3, r = 5e-6, h = 2e-7, vn = 0.01;
  const LubricationConstants l = lubrication_constants(eta, r, r);
  EXPECT_NEAR(lubrication_force(l, vn, h), -1.5 * kPi * eta * r * r * vn / h,
              1e-14 * 1.5 * kPi * eta * r * r * vn / h);
  // Below h_min = 0.01 R* (R* = R/2 here) and in contact it is the dashpot at h_min.
  EXPECT_DOUBLE_EQ(lubrication_force(l, vn, 0.001 * r), lubrication_force(l, vn, 0.005 * r));
  EXPECT_DOUBLE_EQ(lubrication_force(l, vn, -1e-8), lubrication_force(l, vn, 0.005 * r));
  EXPECT_DOUBLE_EQ(lubrication_damping(l), 1.5 * kPi * eta * r * r / (0.005 * r));
  // Unequal: 6 pi eta R*^2 with R* = 5 * 1 / 6 µm.
  const double rs = 5e-6 * 1e-6 / 6e-6;
  EXPECT_NEAR(lubrication_constants(eta, 5e-6, 1e-6).coefficient, 6 * kPi * eta * rs * rs,
              1e-15 * 6 * kPi * eta * rs * rs);
  // Resists motion either way: pulls on opening, pushes on closing.
  EXPECT_LT(lubrication_force(l, +vn, h), 0.0);
  EXPECT_GT(lubrication_force(l, -vn, h), 0.0);
}

// Two equal spheres joined by a bond with no capillary pull (kappa = 0), closing at v0: with the
// lubrication force alone, m* dv/dt = -c v / h, v = dh/dt, c = 6 pi eta R*^2, so
//   v(h) = v0 + (c / m*) ln(h0 / h),
// and they come to rest at h_stop = h0 exp(v0 m* / c) (v0 < 0), never touching.
constexpr double kR = 5e-6, kDensity = 2600.0, kEta = 1e-3, kH0 = 1e-7, kV0 = -0.1;

struct Approach {
  double worst_speed_error;  // largest |v - v(h)| / |v0| along the way
  double final_gap_error;    // |h - h_stop| / h_stop at the end
  double final_speed;        // |v| / |v0| at the end
  std::size_t bonds;
};

Approach approach(double dt) {
  ParticleStore p;
  p.add(0, {0, 0, 0}, kR, kDensity);
  p.add(1, {2 * kR + kH0, 0, 0}, kR, kDensity);
  p.set_velocity(0, {-kV0 / 2, 0, 0});
  p.set_velocity(1, {+kV0 / 2, 0, 0});
  const double m_eff = 1.0 / (p.inv_mass[0] + p.inv_mass[1]);
  const double c = 6 * kPi * kEta * (kR / 2) * (kR / 2);
  const double h_stop = kH0 * std::exp(kV0 * m_eff / c);
  EXPECT_GT(h_stop, 0.3 * kH0) << "the test should stop well short of contact";
  EXPECT_GT(h_stop, 0.01 * kR / 2) << "and above h_min";

  ContactParams params;
  params.kappa = 0.0;
  params.laws.set(kBridgeViscosity, kEta);
  Simulation sim(std::move(p), params, dt, 0.2 * kR);
  LiquidParams liquid;
  liquid.total_volume = std::pow(5 * kH0, 3);  // h_max = 5 h0: the bond holds throughout
  sim.activate_liquid(liquid);
  const auto gap = [&] {
    const ParticleStore& q = sim.particles();
    return q.x[1] - q.x[0] - 2 * kR;
  };
  const auto closing_speed = [&] {
    const ParticleStore& q = sim.particles();
    return q.vx[1] - q.vx[0];
  };
  const double tau = m_eff * h_stop / c;  // the last e-folding of the approach
  // Without the viscosity the same spheres would touch long before the end.
  EXPECT_LT(kH0 + kV0 * 20 * tau, 0.0);
  Approach a{};
  const auto steps = static_cast<std::uint64_t>(std::ceil(0.1 * tau / dt));
  for (int k = 0; k < 200; ++k) {
    sim.run(steps);
    const double v_of_h = kV0 + c / m_eff * std::log(kH0 / gap());
    a.worst_speed_error =
        std::max(a.worst_speed_error, std::abs(closing_speed() - v_of_h) / std::abs(kV0));
  }
  a.final_gap_error = std::abs(gap() - h_stop) / h_stop;
  a.final_speed = std::abs(closing_speed()) / std::abs(kV0);
  a.bonds = sim.liquid()->counters(sim).bonds;
  return a;
}

TEST(BridgeViscosity, TwoBondedSpheresCloseAsTheLubricationEquationSolves) {
  const Approach coarse = approach(1e-10), fine = approach(5e-11);  // tau / 3200, tau / 6400
  std::cout << "largest |v - v(h)| / |v0|: " << coarse.worst_speed_error << " (dt 1e-10), "
            << fine.worst_speed_error
            << " (5e-11); |h - h_stop| / h_stop: " << coarse.final_gap_error << ", "
            << fine.final_gap_error << "\n";
  EXPECT_LT(coarse.worst_speed_error, 2e-4);
  EXPECT_LT(coarse.final_gap_error, 2e-4);
  // The error is the step's (the force sees half-step velocities): halving it halves the error.
  EXPECT_LT(fine.worst_speed_error, 0.6 * coarse.worst_speed_error);
  EXPECT_LT(fine.final_gap_error, 0.6 * coarse.final_gap_error);
  EXPECT_LT(fine.final_speed, 1e-6);
  EXPECT_EQ(fine.bonds, 1u);
}

TEST(BridgeViscosity, ItsDashpotAtHMinCountsInTheDampingLimit) {
  SizeClasses sizes;
  sizes.r_min = sizes.r_max = 5e-6;
  sizes.density = 2600.0;
  ContactParams c;
  c.damping_law = law_index<DampingLaws>("viscous");
  c.gamma_n = c.gamma_t = 5e-5;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * 125e-18;
  // Without it the tangential channel binds: 12 contacts, 3.5 gamma_t.
  EXPECT_NEAR(stability_limits(c, sizes).dt_damping, 2 * m / (12 * 3.5 * 5e-5), 1e-12 * m / 5e-5);
  // eta = 0.05 Pa s: 6 pi eta R*^2 / (0.01 R*) = 600 pi eta R* with R* = 2.5 µm, 2.36e-4 N s/m
  // on the normal channel, beside gamma_n.
  c.laws.set(kBridgeViscosity, 0.05);
  const double gv = 600 * kPi * 0.05 * 2.5e-6;
  EXPECT_NEAR(stability_limits(c, sizes).dt_damping, 2 * m / (12 * (5e-5 + gv)), 1e-12 * m / gv);
}

}  // namespace
}  // namespace agglo
