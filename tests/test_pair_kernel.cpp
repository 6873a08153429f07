// The branch-free pair kernel (forces.cpp: a vectorised loop of selects, run as its AVX2 clone
// where the processor has AVX2) against the contact laws of contact_law.hpp written the plain,
// branchy way, pair by pair: every output must be the same to the bit, for pairs apart and in
// contact, sticking and sliding, with and without a carried spring, dry and wet.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

#include "agglo/base/random.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/pair_coefficients.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

struct Reference {
  Vec3 force, n, torque_lever, spring;
  double normal = 0, capillary = 0, gap = 0, lubrication = 0;
  bool sliding = false;
};

// The pair law written plainly with the functions of contact_law.hpp, in the kernel's order of
// operations (the contact force, then the bridge's pull along n): a kernel that changes a rounding
// fails here.
Reference reference(const ParticleStore& p, int i, int j, const ContactParams& c, Vec3 spring,
                    double bond_volume, double spring_dt) {
  Reference r;
  const double ri = p.radius[i], rj = p.radius[j];
  const Vec3 d = p.position(j) - p.position(i);
  const double dist = norm(d);
  const Vec3 n = (1.0 / dist) * d;
  const double h = dist - ri - rj;
  r.n = n;
  r.gap = h;
  double fc = 0.0;
  if (bond_volume > 0.0)
    with_bridge_law(c.bridge_law, [&]<class Law>(Law) {
      fc = bridge_force<Law>(Law::constants(c, ri, rj), h, bond_volume, c.contact_angle);
    });
  r.capillary = fc;
  // The bridge's lubrication last (lubrication_forces_of_chunk), on v_n = (v_j - v_i) . n.
  const auto add_lubrication = [&] {
    if (!(bond_volume > 0.0 && c.laws[kBridgeViscosity] > 0.0)) return;
    const double vn =
        (p.vx[j] - p.vx[i]) * n.x + (p.vy[j] - p.vy[i]) * n.y + (p.vz[j] - p.vz[i]) * n.z;
    const double fv =
        lubrication_force(lubrication_constants(c.laws[kBridgeViscosity], ri, rj), vn, h);
    r.lubrication = fv;
    r.normal += fv;
    r.force = {r.force.x + fv * n.x, r.force.y + fv * n.y, r.force.z + fv * n.z};
  };
  if (!(h < 0.0)) {
    r.normal = 0.0 + fc;
    r.force = {r.normal * n.x + 0.0, r.normal * n.y + 0.0, r.normal * n.z + 0.0};
    add_lubrication();
    return r;
  }
  const Vec3 vc = p.velocity(j) - p.velocity(i) -
                  cross(rj * p.angular_velocity(j) + ri * p.angular_velocity(i), n);
  const double vn = dot(vc, n);
  const Vec3 vt = vc - vn * n;
  const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
  // The normal and tangential laws through their scalar form (laws/contact.hpp).
  ContactForceOfLaws law{};
  Dashpots dashpots{};
  with_contact_laws(c.normal_law, c.tangential_law,
                    [&]<class Normal, class Tangential>(Normal, Tangential) {
                      const double r_eff = effective_radius(ri, rj);
                      law = contact_force<Normal, Tangential>(c, Normal::constant(c, r_eff),
                                                              Tangential::constant(c, r_eff), h);
                      dashpots = contact_dashpots<Normal, Tangential>(c, r_eff, m_eff);
                    });
  const double gn = dashpots.normal, gt = dashpots.tangential;
  const double fe = law.elastic, fd = normal_damping(gn, vn, h);
  const Vec3 trial = spring_onto_tangent_plane(spring, n) + spring_dt * vt;
  const TangentialForce t = tangential_force(law.stiffness, gt, c.friction, fe + fd, trial, vt);
  r.spring = t.spring;
  r.sliding = t.sliding;
  // The contact part first, then the bridge's pull along n (capillary_forces_of_chunk in
  // forces.cpp).
  const Vec3 contact = (fe + fd) * n + t.force;
  r.normal = fe + fd;
  r.force = contact;
  if (bond_volume > 0.0) {
    r.normal += fc;
    r.force = {contact.x + fc * n.x, contact.y + fc * n.y, contact.z + fc * n.z};
  }
  add_lubrication();
  r.torque_lever = cross(n, t.force);
  return r;
}

// Every force output of pair q against the reference, to the bit; zeros keep their sign too (a -0
// would change sums downstream).
void expect_outputs_equal(const PairForces& out, std::size_t q, const Reference& r) {
  EXPECT_EQ(out.gap[q], r.gap);
  EXPECT_EQ(out.nx[q], r.n.x);
  EXPECT_EQ(out.ny[q], r.n.y);
  EXPECT_EQ(out.nz[q], r.n.z);
  EXPECT_EQ(out.force(q).x, r.force.x);
  EXPECT_EQ(out.force(q).y, r.force.y);
  EXPECT_EQ(out.force(q).z, r.force.z);
  EXPECT_EQ(out.torque_lever(q).x, r.torque_lever.x);
  EXPECT_EQ(out.torque_lever(q).y, r.torque_lever.y);
  EXPECT_EQ(out.torque_lever(q).z, r.torque_lever.z);
  EXPECT_EQ(out.normal(q), r.normal);
  EXPECT_EQ(out.capillary(q), r.capillary);
  EXPECT_EQ(out.sliding[q] != 0, r.sliding);
  EXPECT_EQ(std::signbit(out.force(q).x), std::signbit(r.force.x));
  EXPECT_EQ(std::signbit(out.normal(q)), std::signbit(r.normal));
}

// "dry", or wet under the bridge law of this name; with "+viscosity": and the bridges'
// lubrication; with "+hertz", "+mindlin": under those contact laws (laws/contact_laws.hpp); with
// "+theta0": a contact angle of 0 instead of 0.2.
class PairKernel : public ::testing::TestWithParam<std::string> {};

TEST_P(PairKernel, EqualsTheContactLawsBitForBit) {
  const std::string law = GetParam().substr(0, GetParam().find('+'));
  const bool wet = law != "dry";
  const auto with = [&](const std::string& part) {
    return GetParam().find("+" + part) != std::string::npos;
  };
  // Polydisperse, overlapping, spinning: about half the listed pairs touch.
  ParticleStore p = test::jittered_cluster(9, 4.6e-6, 5e-6, 0.05, 0.3, 11);
  ContactParams c;
  c.friction = 0.4;
  c.damping_law = law_index<DampingLaws>("capped");
  c.laws.set(kDampingRatio, 0.7);
  // The paper's theta = 0 with "+theta0" (the kernel skips the division by 1 + theta/2 there).
  c.contact_angle = with("theta0") ? 0.0 : 0.2;
  if (wet) c.bridge_law = bridge_law_index(law);
  if (with("viscosity")) c.laws.set(kBridgeViscosity, 1e-3);
  if (with("hertz")) c.normal_law = law_index<NormalLaws>("hertz");
  if (with("mindlin")) c.tangential_law = law_index<TangentialLaws>("mindlin");
  // Hertz or Mindlin alone with constant dashpots (5e-6 N s/m: below the springs here, so
  // contacts slide and stick both); together under the capped dashpots of the other cases, capped
  // at their stiffness at 1 % overlap.
  if (with("hertz") != with("mindlin")) {
    c.damping_law = law_index<DampingLaws>("viscous");
    c.gamma_n = c.gamma_t = 5e-6;
  }
  ASSERT_LT(c.bridge_law, kBridgeLawCount);
  ASSERT_LT(c.normal_law, std::tuple_size_v<NormalLaws>);
  ASSERT_LT(c.tangential_law, std::tuple_size_v<TangentialLaws>);
  PairList pairs;
  pairs.build(p, 1e-6, 0.2 * p.min_radius());
  PairCoefficients coefficients;
  coefficients.update(p, pairs, c);
  PairState state;
  state.reset(pairs.size());
  Random rng(5);
  std::size_t touching = 0, sliding = 0, degenerate = 0, bonded = 0, stretched = 0, ruptured = 0,
              lubricated = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const double kind = rng.uniform();
    const Vec3 n = p.position(pairs.second[q]) - p.position(pairs.first[q]);
    if (kind < 0.25) {
      // No spring yet.
    } else if (kind < 0.35) {
      // A spring along n: it has no part in the tangent plane (the degenerate case).
      const Vec3 s = (1e-9 / norm(n)) * n;
      state.spring_x[q] = s.x, state.spring_y[q] = s.y, state.spring_z[q] = s.z;
      ++degenerate;
    } else {
      // Small (sticks) to large (slides).
      const double size = kind < 0.7 ? 1e-10 : 1e-7;
      state.spring_x[q] = size * rng.uniform(-1, 1);
      state.spring_y[q] = size * rng.uniform(-1, 1);
      state.spring_z[q] = size * rng.uniform(-1, 1);
    }
    if (wet && rng.uniform() < 0.7) {
      // h_max from 0.5 µm down to 0.05 µm: bridges that hold and bridges past their rupture.
      state.bond_volume[q] = 1e-19 * std::pow(10.0, -3.0 * rng.uniform());
      ++bonded;
    }
  }
  const PairState before = state;
  const double dt = 1e-9;
  PairForces out;
  out.resize(pairs.size(), p.size());
  compute_pair_forces(p, pairs, coefficients, state, c, dt, out);

  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const Reference r = reference(p, pairs.first[q], pairs.second[q], c,
                                  {before.spring_x[q], before.spring_y[q], before.spring_z[q]},
                                  before.bond_volume[q], dt);
    const bool contact = r.gap < 0.0;
    touching += contact;
    const bool bond = before.bond_volume[q] > 0.0;
    stretched += bond && !contact && r.capillary < 0.0;
    ruptured += bond && !contact && r.capillary == 0.0;
    lubricated += bond && c.laws[kBridgeViscosity] > 0.0 && r.lubrication != 0.0;
    sliding += r.sliding;
    SCOPED_TRACE(::testing::Message() << "pair " << q << (contact ? " in contact" : " apart"));
    expect_outputs_equal(out, q, r);
    EXPECT_EQ(state.spring_x[q], r.spring.x);
    EXPECT_EQ(state.spring_y[q], r.spring.y);
    EXPECT_EQ(state.spring_z[q], r.spring.z);
    if (::testing::Test::HasFailure()) break;
  }
  std::cout << touching << " of " << pairs.size() << " pairs touch, " << sliding << " slide, "
            << degenerate << " degenerate springs, " << bonded << " bonds (" << stretched
            << " stretched, " << ruptured << " beyond rupture)\n";
  // The scene covers every branch of the law, and the kernel's blocks (512 pairs) and chunks
  // (128) whole and cut short: 1944 pairs.
  EXPECT_GT(pairs.size(), 3u * 512u);
  EXPECT_NE(pairs.size() % 128u, 0u);
  EXPECT_GT(touching, pairs.size() / 5);
  EXPECT_LT(touching, pairs.size());
  EXPECT_GT(sliding, 10u);
  EXPECT_GT(touching - sliding, 10u);
  EXPECT_GT(degenerate, 10u);
  if (wet) {
    EXPECT_GT(bonded, pairs.size() / 2);
    EXPECT_GT(stretched, 50u) << "bridges stretched within their rupture distance";
    EXPECT_GT(ruptured, 50u) << "bonds beyond their rupture distance";
    if (c.laws[kBridgeViscosity] > 0.0) {
      EXPECT_GT(lubricated, bonded / 2) << "bonds with a lubrication force";
    }
  }
  if (!wet) return;

  // A second step on the same coefficients, every other pair of one chunk (pairs 256..383) with
  // another volume (bonds formed, broken, handed out anew) and the rest as they were: the kernel
  // keeps each bond's scale while its V_b stays and works it out again where it changed; the
  // forces are the laws' either way.
  PairState again = before;
  std::size_t changed_stretched = 0;
  for (std::size_t q = 2 * 128; q < 3 * 128; q += 2) {
    const double v = before.bond_volume[q];
    again.bond_volume[q] = v == 0.0 ? 3e-20 : (q % 3 == 0 ? 0.0 : 2.0 * v);
  }
  const PairState before_again = again;
  PairForces out2;
  out2.resize(pairs.size(), p.size());
  compute_pair_forces(p, pairs, coefficients, again, c, dt, out2);
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const Reference r = reference(p, pairs.first[q], pairs.second[q], c,
                                  {before.spring_x[q], before.spring_y[q], before.spring_z[q]},
                                  before_again.bond_volume[q], dt);
    SCOPED_TRACE(::testing::Message() << "second step, pair " << q);
    changed_stretched +=
        before_again.bond_volume[q] != before.bond_volume[q] && r.gap >= 0.0 && r.capillary < 0.0;
    expect_outputs_equal(out2, q, r);
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(changed_stretched, 10u) << "stretched bridges whose volume changed";

  // A third: every listed pair a bond of one volume, as the uniform rule hands out, then the list
  // built again with a shorter reach and the same volume on every pair. Other pairs now stand at
  // the same indices with the same V_b: scales kept from the old list would be wrong.
  constexpr double kUniformVolume = 1e-19;
  PairState uniform;
  uniform.reset(pairs.size());
  std::fill(uniform.bond_volume.begin(), uniform.bond_volume.end(), kUniformVolume);
  compute_pair_forces(p, pairs, coefficients, uniform, c, dt, out2);
  const std::size_t wide = pairs.size();
  pairs.build(p, 0.1e-6, 0.05 * p.min_radius());
  ASSERT_LT(pairs.size(), wide);
  coefficients.update(p, pairs, c);
  uniform.reset(pairs.size());
  std::fill(uniform.bond_volume.begin(), uniform.bond_volume.end(), kUniformVolume);
  out2.resize(pairs.size(), p.size());
  compute_pair_forces(p, pairs, coefficients, uniform, c, dt, out2);
  std::size_t stretched_after_rebuild = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const Reference r = reference(p, pairs.first[q], pairs.second[q], c, {}, kUniformVolume, dt);
    SCOPED_TRACE(::testing::Message() << "after the rebuild, pair " << q);
    stretched_after_rebuild += r.gap >= 0.0 && r.capillary < 0.0;
    expect_outputs_equal(out2, q, r);
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(stretched_after_rebuild, 10u);
}

// The paper's bridges where its exponential leaves the kernel's vector form (base/exponential.hpp:
// 2^-54 <= |x| < 512): touching to the bit (h = 0, x = -0), nearly touching, and stretched so far
// in units of their decay length (tiny bridges at their rupture distance) that e^x is tiny,
// subnormal or 0. Each pair alone, at the paper's theta = 0: the kernel's f_c is the law's scalar
// form to the bit, and -kappa R_g e^(-h / lambda) worked out here with std::exp.
TEST(PairKernel, BridgesOutsideTheVectorExponentialTakeTheExactOne) {
  ContactParams c;
  c.contact_angle = 0.0;
  c.bridge_law = bridge_law_index("richefeu");
  const double kR = std::ldexp(1.0, -18);  // a power of two: two spheres touch to the bit
  const double kPrefactor = 0.9;           // the default c_lambda
  ASSERT_EQ(c.laws[kLambdaPrefactor], kPrefactor);
  // (V_b, h / h_max) with h_max = V_b^(1/3) at theta = 0, and x = -h / lambda = -(h / h_max)
  // sqrt(R_h) V_b^(-1/6) for equal spheres (R_h = R): x = -0 (touching), -3.7e-19 (one ulp of 2R
  // apart under a large bridge), -1.6 and -3.2 (the table path), -195, -581, -618, -693 (e^x
  // normal), -720 (subnormal) and -907 (0).
  constexpr double kOneUlp = -1.0;  // a gap of one ulp of 2R
  const std::vector<std::pair<double, double>> bonds = {
      {1e-19, 0.0},  {1e-10, kOneUlp}, {1e-19, 0.5}, {1e-19, 1.0}, {1e-30, 0.9},
      {2e-33, 0.95}, {1e-33, 0.9},     {5e-34, 0.9}, {4e-34, 0.9}, {1e-34, 0.9}};
  ParticleStore p;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    // Side by side along y, each pair along x from 0: every gap to the same precision.
    const double y = 20.0 * kR * static_cast<double>(k);
    const double x = bonds[k].second == kOneUlp
                         ? std::nextafter(2.0 * kR, 1.0)
                         : 2.0 * kR + bonds[k].second * std::cbrt(bonds[k].first);
    p.add(static_cast<std::int64_t>(2 * k), {0.0, y, 0.0}, kR, 2500.0);
    p.add(static_cast<std::int64_t>(2 * k + 1), {x, y, 0.0}, kR, 2500.0);
  }
  PairList pairs;
  pairs.build(p, 1e-6, 0.2 * kR);
  ASSERT_EQ(pairs.size(), bonds.size());
  PairCoefficients coefficients;
  coefficients.update(p, pairs, c);
  PairState state;
  state.reset(pairs.size());
  for (std::size_t q = 0; q < pairs.size(); ++q)
    state.bond_volume[q] = bonds[static_cast<std::size_t>(pairs.first[q]) / 2].first;
  PairForces out;
  out.resize(pairs.size(), p.size());
  compute_pair_forces(p, pairs, coefficients, state, c, 1e-9, out);
  const double contact_force = -c.kappa * kR;  // -kappa sqrt(R R)
  std::size_t outside = 0, subnormal = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const double v = state.bond_volume[q], h = out.gap[q];
    SCOPED_TRACE(::testing::Message() << "V_b " << v << ", h " << h);
    ASSERT_GE(h, 0.0);
    ASSERT_TRUE(within_rupture_distance(h, v, 0.0));
    const double x = -h / (kPrefactor * std::sqrt(v / kR));
    outside += !(std::abs(x) >= 0x1p-54 && std::abs(x) < 512.0);
    const double expected = contact_force * std::exp(x);
    subnormal += expected != 0.0 && std::abs(expected) < 0x1p-1022;
    EXPECT_EQ(out.capillary(q),
              bridge_force<RichefeuBridge>(RichefeuBridge::constants(c, kR, kR), h, v, 0.0));
    if (h == 0.0) {
      EXPECT_EQ(out.capillary(q), contact_force);
    } else if (std::abs(expected) < 1e-300) {
      EXPECT_NEAR(out.capillary(q), expected, 1e-320);
    } else {
      // x here and the law's differ by a few roundings, which e^x multiplies by |x|.
      EXPECT_LE(std::abs(out.capillary(q) - expected),
                1e-14 * std::max(1.0, std::abs(x)) * std::abs(expected));
    }
  }
  // Touching, below 2^-54 and beyond 512 (e^x normal, subnormal and 0) all met.
  EXPECT_EQ(outside, 7u);
  EXPECT_GE(subnormal, 1u);
}

// Dry, every listed bridge law, the paper's law with the bridges' viscosity and at theta = 0, and
// each contact law beside the paper's springs, dry and wet.
std::vector<std::string> kernel_cases() {
  std::vector<std::string> cases{"dry"};
  for (const std::string& law : bridge_law_names())
    cases.push_back(law);
  cases.push_back("richefeu+viscosity");
  cases.push_back("richefeu+theta0");
  for (const char* laws : {"+hertz", "+mindlin", "+hertz+mindlin"}) {
    cases.push_back(std::string("dry") + laws);
    cases.push_back(std::string("richefeu") + laws);
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Agglo, PairKernel, ::testing::ValuesIn(kernel_cases()),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '+', '_');
                           return name;
                         });

}  // namespace
}  // namespace agglo
