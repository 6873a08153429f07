// The force laws of docs/model.md#contact-forces (contact_law.hpp) against the equations evaluated
// independently: by literal arithmetic in the test and by reference values worked out beforehand at
// 30 digits (mpmath), never against the code's own output.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {
namespace {

constexpr double kPi = std::numbers::pi;

// |a - b| <= rel * |b|, for checks against independently computed values.
::testing::AssertionResult near_rel(double a, double b, double rel) {
  if (std::abs(a - b) <= rel * std::abs(b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a << " vs expected " << b << " (rel. error " << std::abs(a - b) / std::abs(b) << ")";
}

// The dashpots of the damping law called `law` (laws/damping_laws.hpp) for a pair of effective
// mass m* on the springs k_n, k_t, with Table 1's gamma_n = gamma_t = gamma and zeta.
Dashpots dashpots_of(std::string_view law, double gamma, double zeta, double k_n, double k_t,
                     double effective_mass) {
  ContactParams c;
  c.gamma_n = c.gamma_t = gamma;
  c.laws.set(kDampingRatio, zeta);
  Dashpots d{-1.0, -1.0};
  with_law<DampingLaws>(law_index<DampingLaws>(law), [&]<class Damping>(Damping) {
    d = Damping::dashpots(c, {k_n, k_t}, effective_mass);
  });
  return d;
}
double normal_dashpot(std::string_view law, double gamma, double zeta, double k_n, double m) {
  return dashpots_of(law, gamma, zeta, k_n, 800.0, m).normal;
}
double tangential_dashpot(std::string_view law, double gamma, double zeta, double k_n, double k_t,
                          double m) {
  return dashpots_of(law, gamma, zeta, k_n, k_t, m).tangential;
}

// One pair R_i = 5 µm with partner R_j, with its size ratio and means written out by hand, and the
// 30-digit reference values of lambda (eq. 4), h_max (eq. 3) and the force at h_max and h_max/2.
struct BridgeCase {
  double r_j;
  double size_ratio;        // max(R_i/R_j, R_j/R_i), by hand
  double harmonic_radius;   // 2 R_i R_j / (R_i + R_j), by hand
  double geometric_radius;  // sqrt(R_i R_j), by hand
  double theta;
  double lambda_ref, h_max_ref, force_at_h_max_ref, force_at_half_ref;
};

constexpr double kRi = 5e-6;
constexpr double kKappa = 0.45;
// V_b = 0.006 (pi/6) d^3 with d = 10 µm (docs/model.md#how-much-liquid): 3.14159...e-18 m^3.
const double kBondVolume = 0.006 * (kPi / 6.0) * 1e-15;

const BridgeCase kCases[] = {
    // R_j = 5 µm: r = 1, R_h = 5 µm, R_g = 5 µm
    {5e-6, 1.0, 5e-6, 5e-6, 0.0, 7.1339891356908194e-07, 1.4645918875615232e-06,
     -2.8879238472201443e-07, -8.0609110255884387e-07},
    {5e-6, 1.0, 5e-6, 5e-6, 0.3, 7.1339891356908194e-07, 1.6842806706957517e-06,
     -2.1224927712138817e-07, -6.9105779318601377e-07},
    // R_j = 2.5 µm: r = 2, R_h = 2*5*2.5/7.5 = 10/3 µm, R_g = sqrt(12.5) µm
    {2.5e-6, 2.0, 10.0 / 3.0 * 1e-6, 3.5355339059327378e-6, 0.0, 6.1782158218304412e-07,
     1.4645918875615232e-06, -1.4864155399803842e-07, -4.8629956230267008e-07},
    {2.5e-6, 2.0, 10.0 / 3.0 * 1e-6, 3.5355339059327378e-6, 0.3, 6.1782158218304412e-07,
     1.6842806706957517e-06, -1.0416243998261029e-07, -4.070889672140982e-07},
    // R_j = 1 µm: r = 5, R_h = 2*5*1/6 = 5/3 µm, R_g = sqrt(5) µm
    {1e-6, 5.0, 5.0 / 3.0 * 1e-6, 2.2360679774997897e-6, 0.0, 5.5259642229110379e-07,
     1.4645918875615232e-06, -7.1064224481946168e-08, -2.6740792157202709e-07},
    {1e-6, 5.0, 5.0 / 3.0 * 1e-6, 2.2360679774997897e-6, 0.3, 5.5259642229110379e-07,
     1.6842806706957517e-06, -4.775227277781635e-08, -2.1920264050665434e-07},
};

TEST(ContactLaw, DecayLengthAndRuptureDistanceMatchEquations3And4) {
  for (const BridgeCase& c : kCases) {
    SCOPED_TRACE(::testing::Message() << "R_j = " << c.r_j << ", theta = " << c.theta);
    // Eq. 4 written out: lambda = c_lambda r^(-1/2) sqrt(V_b / R_h), c_lambda = 0.9.
    const double lambda =
        0.9 * std::pow(c.size_ratio, -0.5) * std::sqrt(kBondVolume / c.harmonic_radius);
    // Eq. 3 written out: h_max = (1 + theta/2) V_b^(1/3).
    const double h_max = (1.0 + c.theta / 2.0) * std::pow(kBondVolume, 1.0 / 3.0);
    EXPECT_TRUE(near_rel(lambda, c.lambda_ref, 1e-14));
    EXPECT_TRUE(near_rel(h_max, c.h_max_ref, 1e-14));

    EXPECT_TRUE(near_rel(decay_length(0.9, kRi, c.r_j, kBondVolume), c.lambda_ref, 1e-13));
    // The decay length is symmetric in the pair.
    EXPECT_TRUE(near_rel(decay_length(0.9, c.r_j, kRi, kBondVolume), c.lambda_ref, 1e-13));
    EXPECT_TRUE(near_rel(rupture_distance(c.theta, kBondVolume), c.h_max_ref, 1e-13));
  }
  // h_max ~ 0.15 d for this bond volume (docs/model.md#how-much-liquid).
  EXPECT_NEAR(rupture_distance(0.0, kBondVolume) / 10e-6, 0.146, 0.001);
}

TEST(ContactLaw, CapillaryForceMatchesEquation2) {
  for (const BridgeCase& c : kCases) {
    SCOPED_TRACE(::testing::Message() << "R_j = " << c.r_j << ", theta = " << c.theta);
    const double rg = std::sqrt(kRi * c.r_j);
    ASSERT_TRUE(near_rel(rg, c.geometric_radius, 1e-15));
    const double lambda = decay_length(0.9, kRi, c.r_j, kBondVolume);
    const double h_max = rupture_distance(c.theta, kBondVolume);
    const double in_contact = -kKappa * c.geometric_radius;  // -kappa R_g

    // In contact (h < 0): -kappa R_g whatever the overlap; also at h = 0 (exp(0) = 1).
    for (double h : {-1e-7, -2.3e-9, -1e-15}) {
      EXPECT_TRUE(near_rel(capillary_force(kKappa, rg, h, lambda, h_max), in_contact, 1e-15));
    }
    EXPECT_TRUE(near_rel(capillary_force(kKappa, rg, 0.0, lambda, h_max), in_contact, 1e-15));

    // Inside the bridge: -kappa R_g exp(-h / lambda), evaluated with the reference lambda.
    for (double frac : {0.1, 0.25, 0.5, 0.8, 0.999}) {
      const double h = frac * c.h_max_ref;
      const double expected = -kKappa * c.geometric_radius * std::exp(-h / c.lambda_ref);
      EXPECT_TRUE(near_rel(capillary_force(kKappa, rg, h, lambda, h_max), expected, 1e-13))
          << "h = " << frac << " h_max";
    }
    EXPECT_TRUE(near_rel(capillary_force(kKappa, rg, 0.5 * h_max, lambda, h_max),
                         c.force_at_half_ref, 1e-12));

    // Exactly at h_max the bridge still holds (0 <= h <= h_max).
    EXPECT_TRUE(
        near_rel(capillary_force(kKappa, rg, h_max, lambda, h_max), c.force_at_h_max_ref, 1e-12));
    // Just past h_max: ruptured.
    EXPECT_EQ(capillary_force(kKappa, rg, std::nextafter(h_max, 1.0), lambda, h_max), 0.0);
    EXPECT_EQ(capillary_force(kKappa, rg, 1.001 * h_max, lambda, h_max), 0.0);
    EXPECT_EQ(capillary_force(kKappa, rg, 10.0 * h_max, lambda, h_max), 0.0);
  }
}

TEST(ContactLaw, CapillaryForceInContactIsKappaRgOfTheModelsTable) {
  // docs/model.md#worked-numbers: kappa R_g for 10-10, 5-5, 10-5, 2-2 and 10-2 µm pairs
  // (diameters).
  struct Row {
    double d_i, d_j, kappa_rg;
  };
  for (const Row& row :
       {Row{10e-6, 10e-6, 2.25e-6}, Row{5e-6, 5e-6, 1.13e-6}, Row{10e-6, 5e-6, 1.59e-6},
        Row{2e-6, 2e-6, 4.5e-7}, Row{10e-6, 2e-6, 1.01e-6}}) {
    const double rg = std::sqrt(0.5 * row.d_i * 0.5 * row.d_j);
    EXPECT_NEAR(-capillary_force(0.45, rg, -1e-9, 1e-7, 1e-6), row.kappa_rg, 0.006 * row.kappa_rg);
  }
}

// Willett et al. (2000), docs/model.md#capillary-bridges:
// f_c = -2 pi gamma_s cos(theta) R_h / (1 + 1.05 S + 2.5 S^2), S = h sqrt(R_h / V_b), for the pairs
// of kCases (gamma_s = 0.072 N/m, V_b = kBondVolume), against 30-digit values (mpmath): in contact,
// at h_max / 4 and at h_max.
TEST(ContactLaw, WillettBridgeMatchesItsClosedForm) {
  struct Row {
    double r_j, theta, in_contact, at_quarter, at_h_max;
  };
  const Row rows[] = {
      {5e-6, 0.0, -2.2619467105846511e-6, -1.1206405042669544e-6, -1.971218669289635e-7},
      {5e-6, 0.3, -2.1609202290791539e-6, -9.5479777540167577e-7, -1.4884064865136854e-7},
      {2.5e-6, 0.0, -1.5079644737231008e-6, -8.608918583560297e-7, -1.8225508652089311e-7},
      {2.5e-6, 0.3, -1.4406134860527692e-6, -7.4809122296990129e-7, -1.3923661814473851e-7},
      {1e-6, 0.0, -7.5398223686155038e-7, -5.171940370669616e-7, -1.5185854926564514e-7},
      {1e-6, 0.3, -7.2030674302638462e-7, -4.6257150748735428e-7, -1.1904843001704491e-7},
  };
  for (const Row& row : rows) {
    SCOPED_TRACE(::testing::Message() << "R_j " << row.r_j << " theta " << row.theta);
    ContactParams c;
    c.surface_tension = 0.072;
    c.contact_angle = row.theta;
    c.kappa = 99.0;  // not Willett's: must not be read
    c.laws.set(kLambdaPrefactor, 99.0);
    const BridgeConstants b = WillettBridge::constants(c, kRi, row.r_j);
    const auto force = [&](double h) {
      return bridge_force<WillettBridge>(b, h, kBondVolume, row.theta);
    };
    const double h_max = rupture_distance(row.theta, kBondVolume);
    EXPECT_TRUE(near_rel(force(-1e-9), row.in_contact, 1e-14));
    EXPECT_TRUE(near_rel(force(0.0), row.in_contact, 1e-14)) << "continuous at contact";
    EXPECT_TRUE(near_rel(force(0.25 * h_max), row.at_quarter, 1e-13));
    EXPECT_TRUE(near_rel(force(h_max), row.at_h_max, 1e-12));
    // Lian et al.'s rupture distance, eq. 3's: nothing beyond it.
    EXPECT_EQ(force(1.001 * h_max), 0.0);
    // Monotone between: the pull weakens as the bridge stretches.
    double last = force(0.0);
    for (double f = 0.05; f <= 1.0; f += 0.05) {
      const double now = force(f * h_max);
      EXPECT_GT(now, last) << "h/h_max " << f;
      last = now;
    }
  }
}

TEST(ContactLaw, BridgeLawsAreListedByName) {
  EXPECT_EQ(bridge_law_names(), (std::vector<std::string>{"richefeu", "willett"}));
  EXPECT_EQ(bridge_law_index("willett"), 1u);
  EXPECT_EQ(bridge_law_index("hertz"), kBridgeLawCount);
  // The paper's law is the default, for a run and for ContactParams made in code.
  EXPECT_EQ(ContactParams().bridge_law, bridge_law_index("richefeu"));
  // Richefeu through the law list gives eq. 2 of the functions above, bit for bit.
  ContactParams c;
  c.kappa = kKappa;
  c.laws.set(kLambdaPrefactor, 0.9);
  for (const BridgeCase& k : kCases) {
    const double h_max = rupture_distance(k.theta, kBondVolume);
    const double lambda = decay_length(0.9, kRi, k.r_j, kBondVolume);
    for (double f : {-0.1, 0.0, 0.3, 1.0, 1.01}) {
      double via_list = 1.0;
      with_bridge_law(c.bridge_law, [&]<class Law>(Law) {
        via_list =
            bridge_force<Law>(Law::constants(c, kRi, k.r_j), f * h_max, kBondVolume, k.theta);
      });
      EXPECT_EQ(via_list, capillary_force(kKappa, std::sqrt(kRi * k.r_j), f * h_max, lambda, h_max))
          << "R_j " << k.r_j << " h/h_max " << f;
    }
  }
}

TEST(ContactLaw, NormalElasticAndDampingSignsAndValues) {
  const double k_n = 1000.0;
  // f_e = k_n max(0, -h): repulsive (positive) in overlap, zero otherwise.
  EXPECT_DOUBLE_EQ(normal_elastic(k_n, -2.25e-9), 2.25e-6);
  EXPECT_DOUBLE_EQ(normal_elastic(k_n, -1e-7), 1e-4);
  EXPECT_GT(normal_elastic(k_n, -1e-18), 0.0);
  EXPECT_EQ(normal_elastic(k_n, 0.0), 0.0);
  EXPECT_EQ(normal_elastic(k_n, 1e-9), 0.0);

  // f_d = -gamma_n v_n while h < 0: approaching (v_n < 0) is resisted by a repulsive force,
  // separating (v_n > 0) by an attractive one.
  const double gamma = 5e-5;
  EXPECT_DOUBLE_EQ(normal_damping(gamma, -0.2, -1e-9), 1e-5);
  EXPECT_DOUBLE_EQ(normal_damping(gamma, 0.2, -1e-9), -1e-5);
  EXPECT_EQ(normal_damping(gamma, 0.0, -1e-9), 0.0);
  // No damping out of contact.
  EXPECT_EQ(normal_damping(gamma, -0.2, 0.0), 0.0);
  EXPECT_EQ(normal_damping(gamma, 0.2, 1e-9), 0.0);
}

TEST(ContactLaw, PairDampingAtModelsWorkedNumbers) {
  const double rho = 2600.0, k_n = 1000.0, gamma = 5e-5;
  // Masses written out: m = rho 4/3 pi R^3.
  const double m10 = rho * 4.0 / 3.0 * kPi * 5e-6 * 5e-6 * 5e-6;       // d = 10 µm
  const double m5 = rho * 4.0 / 3.0 * kPi * 2.5e-6 * 2.5e-6 * 2.5e-6;  // d = 5 µm
  const double m2 = rho * 4.0 / 3.0 * kPi * 1e-6 * 1e-6 * 1e-6;        // d = 2 µm
  EXPECT_TRUE(near_rel(sphere_mass(5e-6, rho), m10, 1e-15));

  struct Row {
    double mi, mj;
    double m_eff_model, zeta_model, dt_gamma_model;  // docs/model.md#worked-numbers, rounded there
    double critical_ref;                             // 2 sqrt(k_n m*), 15 digits (mpmath)
  };
  const Row rows[] = {
      {m10, m10, 6.81e-13, 0.96, 0.07, 5.21796285259981e-05},
      {m5, m5, 8.51e-14, 2.71, 0.59, 1.84482845852641e-05},
      {m10, m5, 1.51e-13, 2.03, 0.33, 2.45977127803522e-05},
      {m2, m2, 5.45e-15, 10.71, 9.18, 4.66708785699276e-06},
      {m10, m2, 1.08e-14, 7.61, 4.63, 6.57401526588204e-06},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(::testing::Message() << "m* = " << r.m_eff_model);
    const double m_eff = r.mi * r.mj / (r.mi + r.mj);
    // The worked numbers of docs/model.md, to the digits printed there.
    EXPECT_NEAR(m_eff, r.m_eff_model, 0.005 * r.m_eff_model);
    const double critical = 2.0 * std::sqrt(k_n * m_eff);
    EXPECT_TRUE(near_rel(critical, r.critical_ref, 1e-13));
    EXPECT_NEAR(gamma / critical, r.zeta_model, 0.006 * r.zeta_model);
    EXPECT_NEAR(1e-9 * gamma / m_eff, r.dt_gamma_model, 0.01 * r.dt_gamma_model + 0.005);

    // viscous: the constant gamma, whatever zeta.
    EXPECT_EQ(normal_dashpot("viscous", gamma, 0.3, k_n, m_eff), gamma);
    // ratio: 2 zeta sqrt(k m*).
    EXPECT_TRUE(
        near_rel(normal_dashpot("ratio", gamma, 0.3, k_n, m_eff), 0.3 * r.critical_ref, 1e-13));
    EXPECT_TRUE(near_rel(normal_dashpot("ratio", gamma, 1.0, k_n, m_eff), r.critical_ref, 1e-13));
    // capped at zeta_cap = 1: Table 1's gamma where it is below critical, critical elsewhere.
    const double capped = normal_dashpot("capped", gamma, 1.0, k_n, m_eff);
    if (r.zeta_model < 1.0) {
      EXPECT_EQ(capped, gamma);
    } else {
      EXPECT_TRUE(near_rel(capped, r.critical_ref, 1e-13));
    }
  }
  // 10-10 µm is the only one of these left untouched by the cap: 0.96 < 1.
  EXPECT_EQ(normal_dashpot("capped", gamma, 1.0, k_n, m10 / 2.0), gamma);
  // With zeta_cap = 0.5 the 10-10 µm pair is capped too, to 0.5 * 5.218e-5.
  EXPECT_TRUE(near_rel(normal_dashpot("capped", gamma, 0.5, k_n, m10 / 2.0),
                       0.5 * 5.21796285259981e-05, 1e-13));
}

TEST(ContactLaw, CappedPerModeCapsTheTangentialDashpotAtItsOwnCriticalValue) {
  // The tangential mode of a pair: stiffness k_t, the contact point's mass m*/3.5 (spin
  // included), so its critical damping is 2 sqrt(k_t m*/3.5). Worked here by hand for Table 1.
  const double k_n = 1000.0, k_t = 800.0, gamma = 5e-5;
  // m* of 2-2 and 10-10 µm pairs (docs/model.md#worked-numbers).
  const double m22 = 5.45e-15, m1010 = 6.81e-13;
  // 2 sqrt(800 x 5.45e-15 / 3.5) = 2.2322e-6 and 2 sqrt(800 x 6.81e-13 / 3.5) = 2.4952e-5.
  EXPECT_NEAR(tangential_dashpot("capped_per_mode", gamma, 1.0, k_n, k_t, m22), 2.2322e-6,
              0.0001e-6);
  EXPECT_NEAR(tangential_dashpot("capped_per_mode", gamma, 1.0, k_n, k_t, m1010), 2.4952e-5,
              0.0001e-5);
  // Never above Table 1's gamma_t: zeta_cap = 4 leaves the 10-10 µm pair untouched.
  EXPECT_EQ(tangential_dashpot("capped_per_mode", gamma, 4.0, k_n, k_t, m1010), gamma);
  // The normal dashpot is capped as "capped" caps it.
  EXPECT_EQ(normal_dashpot("capped_per_mode", gamma, 1.0, k_n, m22),
            normal_dashpot("capped", gamma, 1.0, k_n, m22));
  // Every other law gives the tangential dashpot the normal one's, from k_n, bit for bit.
  for (const char* law : {"viscous", "ratio", "capped"})
    for (double m : {m22, m1010})
      EXPECT_EQ(tangential_dashpot(law, gamma, 0.7, k_n, k_t, m),
                normal_dashpot(law, gamma, 0.7, k_n, m));
}

// Checks the Coulomb reset relation: -(k_t xi + gamma_t v_t) equals f_t.
void expect_spring_consistent(const TangentialForce& t, double k_t, double gamma_t, Vec3 v_t) {
  const Vec3 back = -(k_t * t.spring + gamma_t * v_t);
  const double scale = std::max(norm(t.force), k_t * norm(t.spring)) + 1e-300;
  EXPECT_NEAR(back.x, t.force.x, 1e-14 * scale);
  EXPECT_NEAR(back.y, t.force.y, 1e-14 * scale);
  EXPECT_NEAR(back.z, t.force.z, 1e-14 * scale);
}

TEST(ContactLaw, TangentialForceSticksBelowThreshold) {
  const double k_t = 800.0, gamma_t = 5e-5, mu = 0.5;
  const double fe_fd = 1e-6;  // threshold mu (f_e + f_d) = 5e-7 N
  const Vec3 spring{1e-10, 2e-10, 0.0};
  const Vec3 v_t{0.0, 0.0, 1e-3};
  // Trial by hand: -(800 * (1e-10, 2e-10, 0) + 5e-5 * (0, 0, 1e-3)) = (-8e-8, -1.6e-7, -5e-8),
  // |trial| = sqrt(345) 1e-8 = 1.857e-7 N < 5e-7 N.
  const TangentialForce t = tangential_force(k_t, gamma_t, mu, fe_fd, spring, v_t);
  EXPECT_FALSE(t.sliding);
  EXPECT_DOUBLE_EQ(t.force.x, -8e-8);
  EXPECT_DOUBLE_EQ(t.force.y, -1.6e-7);
  EXPECT_DOUBLE_EQ(t.force.z, -5e-8);
  EXPECT_EQ(t.spring.x, spring.x);
  EXPECT_EQ(t.spring.y, spring.y);
  EXPECT_EQ(t.spring.z, spring.z);

  // Just below the threshold still sticks: |trial| = 0.999 mu f for a pure spring.
  const double limit = mu * fe_fd;
  const Vec3 s2{0.999 * limit / k_t, 0.0, 0.0};
  const TangentialForce t2 = tangential_force(k_t, gamma_t, mu, fe_fd, s2, Vec3{});
  EXPECT_FALSE(t2.sliding);
  EXPECT_DOUBLE_EQ(t2.force.x, -0.999 * limit);
  EXPECT_EQ(t2.spring.x, s2.x);
}

TEST(ContactLaw, TangentialForceSlidesAboveThreshold) {
  const double k_t = 800.0, gamma_t = 5e-5, mu = 0.5;
  const double fe_fd = 1e-6;
  const double limit = 5e-7;  // mu (f_e + f_d) by hand
  const Vec3 spring{1e-9, 2e-9, 0.0};
  const Vec3 v_t{0.0, 0.0, 4e-3};
  // Trial by hand: -(8e-7, 1.6e-6, 2e-7), |trial| = sqrt(0.64 + 2.56 + 0.04) 1e-6 = 1.8e-6 N.
  const Vec3 trial{-8e-7, -1.6e-6, -2e-7};
  const double trial_norm = 1.8e-6;
  ASSERT_NEAR(norm(trial), trial_norm, 1e-20);
  const TangentialForce t = tangential_force(k_t, gamma_t, mu, fe_fd, spring, v_t);
  EXPECT_TRUE(t.sliding);
  // |f_t| = mu (f_e + f_d), along the trial.
  EXPECT_NEAR(norm(t.force), limit, 1e-15 * limit);
  EXPECT_NEAR(t.force.x, limit * trial.x / trial_norm, 1e-15 * limit);
  EXPECT_NEAR(t.force.y, limit * trial.y / trial_norm, 1e-15 * limit);
  EXPECT_NEAR(t.force.z, limit * trial.z / trial_norm, 1e-15 * limit);
  // Spring reset: xi = -(f_t + gamma_t v_t) / k_t, by hand.
  const Vec3 expected_spring{-(limit * trial.x / trial_norm) / k_t,
                             -(limit * trial.y / trial_norm) / k_t,
                             -(limit * trial.z / trial_norm + gamma_t * 4e-3) / k_t};
  EXPECT_NEAR(t.spring.x, expected_spring.x, 1e-15 * norm(spring));
  EXPECT_NEAR(t.spring.y, expected_spring.y, 1e-15 * norm(spring));
  EXPECT_NEAR(t.spring.z, expected_spring.z, 1e-15 * norm(spring));
  expect_spring_consistent(t, k_t, gamma_t, v_t);
  // The reset spring is shorter than the one it replaces.
  EXPECT_LT(norm(t.spring), norm(spring));
}

TEST(ContactLaw, TangentialForceRandomTrialsObeyCoulomb) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double k_t = 800.0, gamma_t = 5e-5;
  int stick = 0, slide = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 spring{1e-9 * u(rng), 1e-9 * u(rng), 1e-9 * u(rng)};
    const Vec3 v_t{0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)};
    const double mu = 0.5 * (1.0 + u(rng));
    const double fe_fd = 2e-6 * u(rng);  // negative half the time
    const TangentialForce t = tangential_force(k_t, gamma_t, mu, fe_fd, spring, v_t);
    const Vec3 trial{-(k_t * spring.x + gamma_t * v_t.x), -(k_t * spring.y + gamma_t * v_t.y),
                     -(k_t * spring.z + gamma_t * v_t.z)};
    const double limit = fe_fd > 0.0 ? mu * fe_fd : 0.0;
    if (norm(trial) <= limit) {
      ++stick;
      EXPECT_FALSE(t.sliding);
      EXPECT_NEAR(norm(t.force - trial), 0.0, 1e-15 * norm(trial));
      EXPECT_EQ(norm(t.spring - spring), 0.0);
    } else {
      ++slide;
      EXPECT_TRUE(t.sliding);
      EXPECT_NEAR(norm(t.force), limit, 1e-14 * norm(trial));
      // Along the trial: the cross product vanishes and the dot product is positive.
      EXPECT_NEAR(norm(cross(t.force, trial)), 0.0, 1e-14 * norm(trial) * norm(trial));
      EXPECT_GE(dot(t.force, trial), 0.0);
      expect_spring_consistent(t, k_t, gamma_t, v_t);
    }
  }
  // Both regimes were exercised.
  EXPECT_GT(stick, 100);
  EXPECT_GT(slide, 100);
}

TEST(ContactLaw, TangentialForceWithZeroOrNegativeThreshold) {
  const double k_t = 800.0, gamma_t = 5e-5;
  const Vec3 spring{3e-10, -1e-10, 2e-10};
  const Vec3 v_t{0.01, 0.0, -0.02};
  // Zero friction, zero f_e + f_d, and negative f_e + f_d (damping pulling harder than the
  // spring pushes) all give no tangential force, and the spring is reset to -gamma_t v_t / k_t.
  for (auto [mu, fe_fd] : {std::pair{0.0, 1e-6}, std::pair{0.5, 0.0}, std::pair{0.5, -1e-6}}) {
    SCOPED_TRACE(::testing::Message() << "mu = " << mu << ", f_e + f_d = " << fe_fd);
    const TangentialForce t = tangential_force(k_t, gamma_t, mu, fe_fd, spring, v_t);
    EXPECT_TRUE(t.sliding);
    EXPECT_EQ(norm(t.force), 0.0);
    EXPECT_NEAR(t.spring.x, -5e-5 * 0.01 / 800.0, 1e-25);
    EXPECT_NEAR(t.spring.y, 0.0, 1e-25);
    EXPECT_NEAR(t.spring.z, 5e-5 * 0.02 / 800.0, 1e-25);
  }
  // Zero threshold and no trial force: nothing happens, nothing is undefined.
  const TangentialForce rest = tangential_force(k_t, gamma_t, 0.5, -1e-6, Vec3{}, Vec3{});
  EXPECT_EQ(norm(rest.force), 0.0);
  EXPECT_EQ(norm(rest.spring), 0.0);
  EXPECT_TRUE(std::isfinite(rest.spring.x) && std::isfinite(rest.force.x));
}

TEST(ContactLaw, SpringOntoTangentPlaneKeepsLengthAndIsOrthogonal) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    Vec3 n{g(rng), g(rng), g(rng)};
    n = (1.0 / norm(n)) * n;
    const Vec3 spring = 1e-9 * Vec3{g(rng), g(rng), g(rng)};
    const Vec3 out = spring_onto_tangent_plane(spring, n);
    EXPECT_NEAR(norm(out), norm(spring), 1e-14 * norm(spring));
    EXPECT_NEAR(dot(out, n), 0.0, 1e-14 * norm(spring));
    // It is the projection scaled up: parallel to spring - (spring . n) n, same sense.
    const Vec3 projected = spring - dot(spring, n) * n;
    EXPECT_NEAR(norm(cross(out, projected)), 0.0, 1e-14 * norm(spring) * norm(projected));
    EXPECT_GT(dot(out, projected), 0.0);
  }
  // A spring already in the tangent plane is left alone.
  const Vec3 in_plane{1e-9, -2e-9, 0.0};
  const Vec3 same = spring_onto_tangent_plane(in_plane, Vec3{0.0, 0.0, 1.0});
  EXPECT_DOUBLE_EQ(same.x, 1e-9);
  EXPECT_DOUBLE_EQ(same.y, -2e-9);
  EXPECT_EQ(same.z, 0.0);
  // A pair rolled by 90 degrees: the old spring along the new normal has no tangent direction;
  // whatever comes out must be finite and in the plane. The zero spring stays zero.
  const Vec3 along = spring_onto_tangent_plane(Vec3{0.0, 0.0, 1e-9}, Vec3{0.0, 0.0, 1.0});
  EXPECT_TRUE(std::isfinite(along.x) && std::isfinite(along.y) && std::isfinite(along.z));
  EXPECT_EQ(along.z, 0.0);
  const Vec3 zero = spring_onto_tangent_plane(Vec3{}, Vec3{1.0, 0.0, 0.0});
  EXPECT_EQ(norm(zero), 0.0);
}

}  // namespace
}  // namespace agglo
