// Conservation laws of a free cloud (no walls) integrated by agglo::Simulation:
// - linear momentum is conserved to round-off (pair forces are equal and opposite);
// - angular momentum changes over each step by exactly the torque the radii-as-lever-arms
// convention
//   leaves over. With F on j at x_j, -F on i at x_i and torques -R_i n x f_t, -R_j n x f_t:
//     sum_i (x_i x F_i + T_i) = sum_pairs (x_j - x_i) x F - (R_i + R_j) n x f_t
//                             = sum_pairs (|x_j - x_i| - R_i - R_j) n x f_t = sum_pairs h n x f_t,
//   since x_j - x_i = |x_j - x_i| n and n x F = n x f_t. Kick-drift-kick changes L by
//   dt/2 S(old) in the first half kick, nothing in the drift (x += dt v leaves x x m v unchanged),
//   and dt/2 S(new) in the second, so L(t + dt) - L(t) = dt/2 (S(t) + S(t + dt)) with S the sum
//   above at each force evaluation. Frictionless: L is conserved;
// - the total energy (kinetic + normal springs + tangential springs) of a damped, dry cloud does
// not
//   grow beyond the integrator's O((dt/t_c)^2) fluctuation, and falls over the run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/measures/measure.hpp"

namespace agglo {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// 216 spheres of size ratio 2 on a rock-salt lattice centred on the origin: large (R ~ 5 µm) and
// small (R ~ 2.5 µm) alternate, so every nearest-neighbour pair is large-small with R_i + R_j
// within a few tens of nm of the spacing. Radii and positions are jittered so that some of these
// pairs overlap by up to ~40 nm and others are apart by up to ~30 nm; random velocities of 0.05-0.5
// m/s
// (~50 nm per 1000 steps of 1e-10 s) and spins (R w ~ 0.3 m/s) make contacts open and close all
// the time.
ParticleStore lattice_cloud(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto direction = [&] {
    Vec3 d{g(rng), g(rng), g(rng)};
    return (1.0 / norm(d)) * d;
  };
  const int cells = 6;
  const double spacing = 7.49e-6, jitter = 15e-9;
  ParticleStore p;
  p.reserve(cells * cells * cells);
  std::int64_t id = 0;
  for (int a = 0; a < cells; ++a) {
    for (int b = 0; b < cells; ++b) {
      for (int c = 0; c < cells; ++c) {
        const bool large = (a + b + c) % 2 == 0;
        const double r = large ? 5e-6 * (1.0 - 0.005 * u(rng)) : 2.5e-6 * (1.0 + 0.005 * u(rng));
        const double half = 0.5 * (cells - 1);
        const Vec3 x{(a - half) * spacing + jitter * (2 * u(rng) - 1),
                     (b - half) * spacing + jitter * (2 * u(rng) - 1),
                     (c - half) * spacing + jitter * (2 * u(rng) - 1)};
        const std::size_t i = p.add(id++, x, r, 2600.0);
        p.set_velocity(i, (0.05 + 0.45 * u(rng)) * direction());
        p.set_angular_velocity(i, (0.3 * u(rng) / r) * direction());
      }
    }
  }
  return p;
}

ContactParams cloud_params(std::string_view damping, double friction) {
  ContactParams c;
  c.k_n = 1000.0;
  c.k_t = 800.0;
  c.gamma_n = 5e-5;
  c.gamma_t = 5e-5;
  c.friction = friction;
  c.damping_law = law_index<DampingLaws>(damping);
  c.laws.set(kDampingRatio, 0.3);
  return c;
}

// Sum over the listed pairs of h n x F, with h and n worked out here from the positions and radii
// and F the pair's force as the kernel stored it (n x F = n x f_t, the normal part drops).
Vec3 lever_torque_sum(const ParticleStore& p, const PairList& list, const PairForces& f) {
  Vec3 s{};
  for (std::size_t q = 0; q < list.size(); ++q) {
    const int i = list.first[q], j = list.second[q];
    const Vec3 d = p.position(j) - p.position(i);
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const double h = dist - p.radius[i] - p.radius[j];
    s += h * cross(n, f.force(q));
  }
  return s;
}

// The size of the terms whose round-off the angular momentum balance carries: the particles' own
// angular momenta and the torques a step applies, each summed in absolute value.
double angular_scale(const ParticleStore& p, double dt) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = p.mass(i);
    s += norm(p.position(i)) * m * norm(p.velocity(i)) + p.inertia(i) * norm(p.angular_velocity(i));
    s += dt * (norm(p.position(i)) * norm(p.force(i)) + norm(p.torque(i)));
  }
  return s;
}

double momentum_scale(const ParticleStore& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    s += p.mass(i) * norm(p.velocity(i));
  return s;
}

// Kinetic + elastic energy, from the positions by a brute-force pair search (independent of the
// pair list) and from the stored tangential springs.
double total_energy(const Simulation& sim, bool count_springs) {
  const ParticleStore& p = sim.particles();
  const ContactParams& c = sim.params();
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass(i) * norm2(p.velocity(i)) + 0.5 * p.inertia(i) * norm2(p.angular_velocity(i));
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double h = norm(p.position(j) - p.position(i)) - p.radius[i] - p.radius[j];
      if (h < 0.0) e += 0.5 * c.k_n * h * h;
    }
  }
  const PairState& s = sim.pair_state();
  for (std::size_t q = 0; count_springs && q < s.size(); ++q) {
    e += 0.5 * c.k_t *
         (s.spring_x[q] * s.spring_x[q] + s.spring_y[q] * s.spring_y[q] +
          s.spring_z[q] * s.spring_z[q]);
  }
  return e;
}

std::string sci(double v) {
  std::ostringstream os;
  os << std::scientific << std::setprecision(3) << v;
  return os.str();
}

struct Tally {
  std::size_t formed = 0, broken = 0, sliding_steps = 0;
  std::set<std::uint64_t> contacts;
  void update(const PairList& list, const PairForces& f) {
    std::set<std::uint64_t> now;
    for (std::size_t q = 0; q < list.size(); ++q) {
      if (f.gap[q] < 0.0) now.insert(list.key(q));
      if (f.sliding[q]) ++sliding_steps;
    }
    for (std::uint64_t k : now)
      formed += contacts.count(k) == 0;
    for (std::uint64_t k : contacts)
      broken += now.count(k) == 0;
    contacts = std::move(now);
  }
};

struct MomentumCase {
  const char* name;
  const char* damping;  // the damping law's name
  double friction;
};
void PrintTo(const MomentumCase& c, std::ostream* os) {
  *os << c.name;
}

class FreeCloud : public ::testing::TestWithParam<MomentumCase> {};

TEST_P(FreeCloud, MomentaFollowTheLeverArmBalance) {
  const MomentumCase& mc = GetParam();
  const double dt = 1e-10;
  const int steps = 3000;
  ParticleStore cloud = lattice_cloud(42);
  const double skin = Simulation::default_skin(cloud);
  Simulation sim(std::move(cloud), cloud_params(mc.damping, mc.friction), dt, skin);

  const Vec3 p0 = linear_momentum(sim.particles());
  const double pscale0 = momentum_scale(sim.particles());
  const Vec3 l_start = angular_momentum(sim.particles());
  Vec3 torque_integral{};
  Tally tally;
  tally.update(sim.pairs(), sim.pair_forces());
  const std::size_t initial_contacts = tally.contacts.size();

  double max_p_err = 0.0, max_l_ratio = 0.0, max_signal_ratio = 0.0, max_pscale = pscale0;
  Vec3 s_old = lever_torque_sum(sim.particles(), sim.pairs(), sim.pair_forces());
  for (int k = 0; k < steps; ++k) {
    const Vec3 l_old = angular_momentum(sim.particles());
    const double scale_old = angular_scale(sim.particles(), dt);
    sim.step();
    const Vec3 s_new = lever_torque_sum(sim.particles(), sim.pairs(), sim.pair_forces());
    const Vec3 l_new = angular_momentum(sim.particles());
    const Vec3 predicted = 0.5 * dt * (s_old + s_new);
    torque_integral += predicted;
    const double tol = 64.0 * kEps * std::max(scale_old, angular_scale(sim.particles(), dt));
    const double err = norm(l_new - l_old - predicted);
    ASSERT_LE(err, tol) << "step " << k << ": dL = (" << (l_new - l_old).x << ", "
                        << (l_new - l_old).y << ", " << (l_new - l_old).z << "), predicted ("
                        << predicted.x << ", " << predicted.y << ", " << predicted.z << ")";
    max_l_ratio = std::max(max_l_ratio, err / tol);
    max_signal_ratio = std::max(max_signal_ratio, norm(predicted) / tol);
    s_old = s_new;

    const double pscale = momentum_scale(sim.particles());
    max_pscale = std::max(max_pscale, pscale);
    max_p_err = std::max(max_p_err, norm(linear_momentum(sim.particles()) - p0));
    tally.update(sim.pairs(), sim.pair_forces());
  }
  EXPECT_LE(max_p_err, 1e-12 * std::max(pscale0, max_pscale)) << "linear momentum drift";

  // The whole run: L(end) - L(0) equals the integral of the lever torque.
  const Vec3 l_end = angular_momentum(sim.particles());
  const double l_scale = angular_scale(sim.particles(), dt);
  EXPECT_LE(norm(l_end - l_start - torque_integral), 1e-12 * l_scale);

  // The scene did what it was built for: contacts formed and broke in numbers.
  EXPECT_GT(initial_contacts, 100u);
  EXPECT_GT(tally.formed, 100u);
  EXPECT_GT(tally.broken, 100u);
  RecordProperty("contacts_formed", static_cast<int>(tally.formed));
  RecordProperty("contacts_broken", static_cast<int>(tally.broken));
  RecordProperty("max_err_over_tol", sci(max_l_ratio));
  RecordProperty("max_signal_over_tol", sci(max_signal_ratio));
  RecordProperty("max_momentum_err_over_scale", sci(max_p_err / std::max(pscale0, max_pscale)));

  if (mc.friction > 0.0) {
    // The lever term is not negligible: it is far above the round-off the check tolerates, so a
    // wrong torque convention (contact point as lever arm, or a sign) could not pass.
    EXPECT_GT(max_signal_ratio, 1e6);
    EXPECT_GT(norm(torque_integral), 1e3 * 1e-12 * l_scale);
    EXPECT_GT(tally.sliding_steps, 100u) << "Coulomb sliding must be exercised";
  } else {
    // Frictionless: no tangential force at all, L conserved.
    // n x F is zero up to the rounding of F = f_n n.
    EXPECT_LE(norm(torque_integral), 1e-12 * l_scale);
    EXPECT_LE(norm(l_end - l_start), 1e-12 * l_scale);
    const ParticleStore& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      ASSERT_EQ(norm(p.torque(i)), 0.0) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Agglo, FreeCloud,
                         ::testing::Values(MomentumCase{"viscous_mu05", "viscous", 0.5},
                                           MomentumCase{"ratio03_mu05", "ratio", 0.5},
                                           MomentumCase{"ratio03_mu0", "ratio", 0.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FreeCloudKinematics, RigidRotationShearsContactsOnlyThroughTheOverlap) {
  // The whole prestressed cluster turning rigidly: v_i = W x x_i, w_i = W. Then the contact
  // velocity of docs/model.md#contact-geometry is
  //   v_c = W x (x_j - x_i) - (R_j + R_i) W x n = (|x_j - x_i| - R_i - R_j) W x n = h W x n,
  // normal to n, so v_n = 0 (no damping: f_n = k_n (-h)) and, with no spring yet,
  // f_t = -gamma_t h W x n: a rigid motion shears a contact only through its overlap.
  ParticleStore cloud = lattice_cloud(3);
  const Vec3 w{2e4, -1e4, 3e4};  // rad/s: R |W| ~ 0.19 m/s for the large spheres
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud.set_velocity(i, cross(w, cloud.position(i)));
    cloud.set_angular_velocity(i, w);
  }
  const ContactParams c = cloud_params("viscous", 0.5);
  const double skin = Simulation::default_skin(cloud);
  const Simulation sim(std::move(cloud), c, 1e-10, skin);
  const ParticleStore& p = sim.particles();
  const PairList& list = sim.pairs();
  const PairForces& f = sim.pair_forces();
  std::size_t contacts = 0;
  for (std::size_t q = 0; q < list.size(); ++q) {
    const int i = list.first[q], j = list.second[q];
    const Vec3 d = p.position(j) - p.position(i);
    const Vec3 n = (1.0 / norm(d)) * d;
    const double h = norm(d) - p.radius[i] - p.radius[j];
    const Vec3 force = f.force(q);
    const Vec3 f_t = force - dot(force, n) * n;
    if (h >= 0.0) {
      EXPECT_EQ(norm(force), 0.0) << "dry pair apart";
      continue;
    }
    ++contacts;
    // |v_c| ~ R |W| ~ 0.2 m/s is cancelled down to |h W| ~ 1e-3 m/s: allow that round-off.
    const double v_round = 1e-13 * norm(w) * norm(d);
    EXPECT_NEAR(dot(force, n), -c.k_n * h, c.gamma_n * v_round + 1e-13 * c.k_n * -h);
    const Vec3 expected = -(c.gamma_t * h) * cross(w, n);
    EXPECT_NEAR(norm(f_t - expected), 0.0, c.gamma_t * v_round) << "pair " << i << "-" << j;
    EXPECT_EQ(f.sliding[q], 0);
  }
  EXPECT_GT(contacts, 100u);
}

// The energy balance holds where the spring energy 1/2 k_t |xi|^2 is a true potential, i.e. where
// the Coulomb reset can only shorten the spring: with no tangential dashpot (gamma_t = 0, the reset
// gives |xi| = mu (f_e + f_d) / k_t < |xi_trial|), or with no friction at all (the spring then
// exerts no force and is left out). With gamma_t > 0 the reset of docs/model.md#contact-forces,
// xi = -(f_t + gamma_t v_t)/k_t (LAMMPS's rule), stores the dashpot force in the spring: a
// fast-sliding contact gets a long spring from nothing, so kinetic + elastic + 1/2 k_t |xi|^2 is
// not a Lyapunov function there (it rises by a few per cent in this cloud) and is not checked.
struct EnergyCase {
  const char* name;
  const char* damping;  // the damping law's name
  double gamma_t, friction;
  bool count_springs;
};
void PrintTo(const EnergyCase& c, std::ostream* os) {
  *os << c.name;
}

class FreeCloudEnergy : public ::testing::TestWithParam<EnergyCase> {};

TEST_P(FreeCloudEnergy, DampedDryCloudDoesNotGainEnergy) {
  // Contact time t_c ~ pi sqrt(m*/k_n) ~ 4e-8 s for the 5-2.5 µm pairs, so (dt/t_c)^2 ~ 6e-6: the
  // velocity-Verlet energy fluctuation is of that order relative to the energy in the springs.
  // Any rise, step to step or above the start, must stay below 1e-5 of the initial energy (none is
  // seen: the damping outweighs the fluctuation).
  const EnergyCase& ec = GetParam();
  const double dt = 1e-10;
  ContactParams params = cloud_params(ec.damping, ec.friction);
  params.gamma_t = ec.gamma_t;
  ParticleStore cloud = lattice_cloud(7);
  const double skin = Simulation::default_skin(cloud);
  Simulation sim(std::move(cloud), params, dt, skin);
  const double e0 = total_energy(sim, ec.count_springs);
  ASSERT_GT(e0, 0.0);
  double e_max = e0, e_prev = e0, worst_step_rise = -e0;
  std::size_t sliding_steps = 0;
  for (int k = 0; k < 3000; ++k) {
    sim.step();
    const double e = total_energy(sim, ec.count_springs);
    e_max = std::max(e_max, e);
    worst_step_rise = std::max(worst_step_rise, e - e_prev);
    e_prev = e;
    for (std::uint8_t s : sim.pair_forces().sliding)
      sliding_steps += s;
  }
  EXPECT_LE(e_max, e0 * (1.0 + 1e-5));
  EXPECT_LE(worst_step_rise, 1e-5 * e0);
  EXPECT_LT(e_prev, 0.5 * e0) << "a damped cloud must lose energy";
  if (ec.friction > 0.0) {
    EXPECT_GT(sliding_steps, 1000u) << "friction must be at work";
  }
  RecordProperty("final_over_initial", sci(e_prev / e0));
  RecordProperty("worst_step_rise_over_initial", sci(worst_step_rise / e0));
  RecordProperty("max_over_initial", sci(e_max / e0));
}

INSTANTIATE_TEST_SUITE_P(Agglo, FreeCloudEnergy,
                         ::testing::Values(EnergyCase{"viscous_gn_mu05", "viscous", 0.0, 0.5, true},
                                           EnergyCase{"ratio03_mu0", "ratio", 5e-5, 0.0, false}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace agglo
