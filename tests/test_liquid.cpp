// Liquid bonds (docs/model.md#liquid): the uniform fixed point against a brute-force search, the
// local redistribution on hand-built scenes against hand-computed volumes, the exact volume audit,
// and cohesion holding a cluster together.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "agglo/engine/stepper.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/liquid/liquid.hpp"
#include "agglo/measures/measure.hpp"
#include "scenes.hpp"

namespace agglo {
namespace {

// The uniform rule of docs/model.md#how-it-is-shared-out read literally: try every N from the
// largest down; N qualifies when the N smallest gaps are all below
// h_max(V_L/N) = (1 + theta/2) (V_L/N)^(1/3).
std::size_t brute_force_bond_count(std::vector<double> gaps, double total, double theta) {
  std::sort(gaps.begin(), gaps.end());
  for (std::size_t n = gaps.size(); n >= 1; --n) {
    const double h_max = (1.0 + theta / 2.0) * std::cbrt(total / static_cast<double>(n));
    bool all_below = true;
    for (std::size_t k = 0; k < n; ++k)
      all_below = all_below && gaps[k] < h_max;
    if (all_below) return n;
  }
  return 0;
}

TEST(UniformFixedPoint, MatchesBruteForceOnRandomGaps) {
  std::mt19937_64 rng(5);
  const double total = 1e-15;  // V_L (m^3): h_max(V_L/N) = 1e-5 N^(-1/3) m
  for (int trial = 0; trial < 400; ++trial) {
    const int m = 1 + static_cast<int>(rng() % 300);
    std::uniform_real_distribution<double> gap(-2e-7, 4e-6);
    std::vector<double> gaps(m);
    // Every fourth set draws from few values, so ties are common.
    for (double& g : gaps)
      g = trial % 4 == 0 ? 1e-7 * static_cast<double>(rng() % 20) : gap(rng);
    std::sort(gaps.begin(), gaps.end());
    for (double theta : {0.0, 0.4})
      ASSERT_EQ(uniform_bond_count(gaps, total, theta), brute_force_bond_count(gaps, total, theta))
          << "trial " << trial << " theta " << theta;
  }
}

// The windowed selection of the uniform rule (only the gaps near a guessed threshold are sorted)
// against a full sort of (gap, index): the same count and the same last pair, whatever the window:
// right, too low, too high, too narrow, empty, infinite; with many ties among the gaps; on lists
// shorter than one of the selection's blocks of 4096 pairs and (one in thirty) of two or three.
TEST(UniformFixedPoint, WindowedSelectionEqualsAFullSortForAnyWindow) {
  std::mt19937_64 rng(9);
  const double total = 1e-15;
  std::vector<WindowPair> scratch;
  for (int trial = 0; trial < 300; ++trial) {
    const int m =
        trial % 30 == 29 ? 8000 + static_cast<int>(rng() % 4000) : static_cast<int>(rng() % 400);
    std::uniform_real_distribution<double> gap(-2e-7, 4e-6);
    AlignedVector<double> gaps(m);
    for (double& g : gaps)
      g = trial % 3 == 0 ? 1e-7 * static_cast<double>(rng() % 20) - 1e-7 : gap(rng);
    std::vector<int> order(m);
    for (int q = 0; q < m; ++q)
      order[q] = q;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return gaps[a] < gaps[b] || (gaps[a] == gaps[b] && a < b); });
    std::vector<double> sorted;
    for (int q : order)
      sorted.push_back(gaps[q]);
    for (double theta : {0.0, 0.4}) {
      const std::size_t n = brute_force_bond_count(sorted, total, theta);
      const int last = n == 0 ? -1 : order[n - 1];
      const double threshold = n == 0 ? 0.0 : sorted[n - 1];
      for (const auto& [centre, width] :
           std::vector<std::pair<double, double>>{{threshold, 1e-8},
                                                  {threshold, 0.0},
                                                  {threshold - 2e-6, 1e-7},
                                                  {threshold + 2e-6, 1e-7},
                                                  {1.0, 1e-9},
                                                  {0.0, INFINITY}}) {
        const UniformBonds got = select_uniform_bonds(gaps, total, theta, centre, width, scratch);
        ASSERT_EQ(got.count, n) << "trial " << trial << " centre " << centre << " width " << width;
        ASSERT_EQ(got.last, last) << "trial " << trial << " centre " << centre << " width "
                                  << width;
      }
    }
  }
}

TEST(UniformFixedPoint, EdgeCases) {
  EXPECT_EQ(uniform_bond_count({}, 1e-15, 0.0), 0u) << "no candidates";
  EXPECT_EQ(uniform_bond_count({1e-3}, 1e-15, 0.0), 0u) << "one pair, too far";
  EXPECT_EQ(uniform_bond_count({5e-6}, 1e-15, 0.0), 1u) << "one pair within cbrt(V_L) = 1e-5";
  EXPECT_EQ(uniform_bond_count({-1e-9, 1e-6}, 0.0, 0.0), 0u) << "no liquid, no bonds";
  // Three pairs at the same gap: h_max(V/3) = 6.93e-6 is below it, h_max(V/2) = 7.94e-6 above:
  // two of the three are bonded (which two: the first by pair key, see MatchesBruteForce...).
  EXPECT_EQ(uniform_bond_count({7e-6, 7e-6, 7e-6}, 1e-15, 0.0), 2u);
  EXPECT_EQ(uniform_bond_count({1e-6, 7e-6, 7e-6, 7e-6}, 1e-15, 0.0), 2u);
  // A perfect lattice (all gaps equal) is bonded, not left dry.
  EXPECT_EQ(uniform_bond_count(std::vector<double>(10, 1e-6), 1e-15, 0.0), 10u);
  // Everything in contact: all bonded whatever V_L.
  EXPECT_EQ(uniform_bond_count(std::vector<double>(1000, -1e-9), 1e-30, 0.0), 1000u);
}

// A scene of a few spheres at rest, wet, in local mode.
struct WetScene {
  std::unique_ptr<Simulation> sim;
  double total;
};

WetScene wet_scene(ParticleStore p, LiquidMode mode) {
  ContactParams c;
  c.friction = 0.0;  // frictionless, as before the defaults came from Config
  c.kappa = 0.45;
  const double skin = Simulation::default_skin(p);
  const double total = liquid_volume(p, 0.018);
  WetScene s{std::make_unique<Simulation>(std::move(p), c, 1e-10, skin), total};
  LiquidParams lp;
  lp.mode = mode;
  lp.total_volume = total;
  s.sim->activate_liquid(lp);
  return s;
}

double bond(const Simulation& sim, int i, int j) {
  const PairList& l = sim.pairs();
  for (std::size_t p = 0; p < l.size(); ++p)
    if (l.first[p] == std::min(i, j) && l.second[p] == std::max(i, j))
      return sim.pair_state().bond_volume[p];
  return -1.0;  // not listed
}

// Moves particle k along +x so that its gap to particle `to` becomes `gap`, then steps once.
void pull(Simulation& sim, int k, int to, double gap) {
  ParticleStore& p = sim.particles();
  const Vec3 d = p.position(k) - p.position(to);
  const Vec3 n = (1.0 / norm(d)) * d;
  p.set_position(k, p.position(to) + (p.radius[k] + p.radius[to] + gap) * n);
  sim.step();
}

TEST(LocalRedistribution, ChainOfThree) {
  // A(5 µm) - B(3 µm) - C(4 µm) along x, 10 nm gaps.
  const double ra = 5e-6, rb = 3e-6, rc = 4e-6, g = 1e-8;
  ParticleStore p;
  p.add(0, {0, 0, 0}, ra, 2600);
  p.add(1, {ra + rb + g, 0, 0}, rb, 2600);
  p.add(2, {ra + 2 * rb + rc + 2 * g, 0, 0}, rc, 2600);
  WetScene s = wet_scene(std::move(p), LiquidMode::local);
  Simulation& sim = *s.sim;
  const double v = s.total;
  ASSERT_DOUBLE_EQ(bond(sim, 0, 1), v / 2);
  ASSERT_DOUBLE_EQ(bond(sim, 1, 2), v / 2);
  const double h_max = rupture_distance(0.0, v / 2);
  ASSERT_GT(sim.pairs().range(), 1.1 * h_max) << "the list covers h_max with a margin";

  pull(sim, 2, 1, 1.1 * h_max);  // B-C breaks
  // B's share (3/7 of V/2) goes to A-B, C's (4/7 of V/2) stays on C as a film.
  EXPECT_NEAR(bond(sim, 0, 1), v / 2 + v / 2 * rb / (rb + rc), 1e-15 * v);
  EXPECT_EQ(bond(sim, 1, 2), 0.0);
  EXPECT_NEAR(sim.liquid()->free_liquid()[2], v / 2 * rc / (rb + rc), 1e-15 * v);
  EXPECT_EQ(sim.liquid()->free_liquid()[1], 0.0);
  EXPECT_EQ(sim.liquid()->counters(sim).broken, 1u);
  EXPECT_LT(sim.liquid()->audit(sim), 1e-15);

  pull(sim, 2, 1, -1e-9);  // C touches B again: the bond takes C's film (B has none)
  EXPECT_NEAR(bond(sim, 1, 2), v / 2 * rc / (rb + rc), 1e-15 * v);
  EXPECT_EQ(sim.liquid()->free_liquid()[2], 0.0);
  EXPECT_EQ(sim.liquid()->counters(sim).formed, 1u);
  EXPECT_LT(sim.liquid()->audit(sim), 1e-15);
}

TEST(LocalRedistribution, StarOfFive) {
  // A 5 µm centre and four 3 µm arms along +x, -x, +y, -y; arms are far apart from each other.
  const double r0 = 5e-6, r = 3e-6, g = 1e-8, d = r0 + r + g;
  ParticleStore p;
  p.add(0, {0, 0, 0}, r0, 2600);
  p.add(1, {d, 0, 0}, r, 2600);
  p.add(2, {-d, 0, 0}, r, 2600);
  p.add(3, {0, d, 0}, r, 2600);
  p.add(4, {0, -d, 0}, r, 2600);
  WetScene s = wet_scene(std::move(p), LiquidMode::local);
  Simulation& sim = *s.sim;
  const double v = s.total, quarter = v / 4;
  for (int k = 1; k <= 4; ++k)
    ASSERT_DOUBLE_EQ(bond(sim, 0, k), quarter) << k;
  const double h_max = rupture_distance(0.0, quarter);

  // Arms 1 and 2 pulled out in the same step: both break, the centre's share of each
  // (5/8 of V/4) is split between the two bonds left, each arm keeps 3/8 of V/4 as a film.
  ParticleStore& q = sim.particles();
  q.set_position(1, {d + 1.2 * h_max, 0, 0});
  q.set_position(2, {-d - 1.2 * h_max, 0, 0});
  sim.step();
  const double to_centre = quarter * r0 / (r0 + r), to_arm = quarter * r / (r0 + r);
  EXPECT_EQ(bond(sim, 0, 1), 0.0);
  EXPECT_EQ(bond(sim, 0, 2), 0.0);
  EXPECT_NEAR(bond(sim, 0, 3), quarter + to_centre, 1e-15 * v);
  EXPECT_NEAR(bond(sim, 0, 4), quarter + to_centre, 1e-15 * v);
  EXPECT_NEAR(sim.liquid()->free_liquid()[1], to_arm, 1e-15 * v);
  EXPECT_NEAR(sim.liquid()->free_liquid()[2], to_arm, 1e-15 * v);
  EXPECT_EQ(sim.liquid()->free_liquid()[0], 0.0);
  EXPECT_LT(sim.liquid()->audit(sim), 1e-15);

  // Arm 3 pulled out next: its whole bond volume splits 5:3; the centre's part goes to arm 4.
  const double b3 = quarter + to_centre;
  pull(sim, 3, 0, 1.1 * rupture_distance(0.0, b3));
  EXPECT_NEAR(bond(sim, 0, 4), quarter + to_centre + b3 * r0 / (r0 + r), 1e-15 * v);
  EXPECT_NEAR(sim.liquid()->free_liquid()[3], b3 * r / (r0 + r), 1e-15 * v);
  EXPECT_EQ(sim.liquid()->counters(sim).bonds, 1u);
  EXPECT_LT(sim.liquid()->audit(sim), 1e-15);
}

TEST(UniformMode, BondedSetMatchesBruteForceOverAllPairs) {
  // The pair list must hold every pair the rule bonds: compare with an O(N^2) search.
  ParticleStore p = test::jittered_cluster(7, 2e-6, 5e-6, 0.01, 0.3, 21);
  WetScene s = wet_scene(std::move(p), LiquidMode::uniform);
  Simulation& sim = *s.sim;
  for (int round = 0; round < 4; ++round) {
    const ParticleStore& q = sim.particles();
    std::vector<std::pair<double, std::pair<int, int>>> all;
    for (std::size_t i = 0; i < q.size(); ++i)
      for (std::size_t j = i + 1; j < q.size(); ++j)
        all.push_back({norm(q.position(j) - q.position(i)) - q.radius[i] - q.radius[j],
                       {static_cast<int>(i), static_cast<int>(j)}});
    std::sort(all.begin(), all.end());
    std::vector<double> gaps;
    for (const auto& a : all)
      gaps.push_back(a.first);
    const std::size_t n = brute_force_bond_count(gaps, s.total, 0.0);
    ASSERT_GT(2 * n, q.size()) << "a wet cluster has many bonds";
    std::vector<std::pair<int, int>> expected, actual;
    for (std::size_t k = 0; k < n; ++k)
      expected.push_back(all[k].second);
    const PairList& l = sim.pairs();
    for (std::size_t b = 0; b < l.size(); ++b)
      if (sim.pair_state().bond_volume[b] > 0.0) {
        actual.push_back({l.first[b], l.second[b]});
        EXPECT_DOUBLE_EQ(sim.pair_state().bond_volume[b], s.total / static_cast<double>(n));
      }
    std::sort(expected.begin(), expected.end());
    ASSERT_EQ(actual, expected) << "round " << round;
    sim.run(500);
  }
  EXPECT_EQ(sim.lost_bonds(), 0u);
}

double min_bond_and_film(const Simulation& sim) {
  double lowest = INFINITY;
  for (double v : sim.pair_state().bond_volume)
    lowest = std::min(lowest, v);
  for (double f : sim.liquid()->free_liquid())
    lowest = std::min(lowest, f);
  return lowest;
}

class Conservation : public ::testing::TestWithParam<LiquidMode> {};

TEST_P(Conservation, AgitatedWetClusterKeepsItsLiquidToRoundOff) {
  // 512 spheres of 3.5..5 µm in a box, agitated hard enough that bonds break and form.
  ParticleStore p = test::jittered_cluster(8, 3.5e-6, 5e-6, 0.02, 3.0, 9);
  ContactParams c;
  c.kappa = 0.45;
  c.friction = 0.3;
  c.damping_law = law_index<DampingLaws>("ratio");
  c.laws.set(kDampingRatio, 0.2);
  const double total = liquid_volume(p, 0.018);
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, 5e-11, skin);
  test::enclose_in_walls(sim, 0.3);
  LiquidParams lp;
  lp.mode = GetParam();
  lp.total_volume = total;
  sim.activate_liquid(lp);
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {
    sim.step();
    if (k % 100 == 0) {
      worst = std::max(worst, sim.liquid()->audit(sim));
      ASSERT_GE(min_bond_and_film(sim), 0.0) << "step " << k;
    }
  }
  const LiquidCounters n = sim.liquid()->counters(sim);
  EXPECT_GT(n.broken, 10u) << "the agitation should break bonds";
  // In local mode a bond forms only where a particle that lost all its bonds touches again: rare
  // in a dense cluster, and covered by the hand-built scenes above.
  if (GetParam() == LiquidMode::uniform) {
    EXPECT_GT(n.formed, 10u) << "and form new ones";
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(sim.liquid()->max_audit_error(), 1e-12);
  EXPECT_EQ(sim.lost_bonds(), 0u);
}

INSTANTIATE_TEST_SUITE_P(BothModes, Conservation,
                         ::testing::Values(LiquidMode::uniform, LiquidMode::local));

struct Spread {
  double escaped;        // fraction of particles beyond the initial outline + 2 d_max
  double gyration_gain;  // radius of gyration, end over start
};

double gyration_radius(const ParticleStore& p, Vec3& centre) {
  centre = {};
  for (std::size_t i = 0; i < p.size(); ++i)
    centre += p.position(i);
  centre = (1.0 / static_cast<double>(p.size())) * centre;
  double sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    sum += norm2(p.position(i) - centre);
  return std::sqrt(sum / static_cast<double>(p.size()));
}

Spread run_cluster(bool wet) {
  // 343 spheres of 8..10 µm (Table 1's size), agitated at 0.25 m/s: a kinetic energy about a
  // twentieth of what it takes to pull a bond apart (kappa R lambda ~ 1.3e-12 J).
  ParticleStore p = test::jittered_cluster(7, 4e-6, 5e-6, -0.002, 0.25, 4);
  ContactParams c;
  c.kappa = 0.45;
  c.friction = 0.4;
  c.damping_law = law_index<DampingLaws>("capped");
  const double total = liquid_volume(p, 0.018);
  Vec3 centre;
  const double rg0 = gyration_radius(p, centre);
  double outline = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    outline = std::max(outline, norm(p.position(i) - centre));
  const double skin = Simulation::default_skin(p);
  Simulation sim(std::move(p), c, 1e-9, skin);
  if (wet) {
    LiquidParams lp;
    lp.total_volume = total;
    sim.activate_liquid(lp);
  }
  sim.run(100000);
  const ParticleStore& q = sim.particles();
  const double rg = gyration_radius(q, centre);
  std::size_t out = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    out += norm(q.position(i) - centre) > outline + 20e-6;
  return {static_cast<double>(out) / static_cast<double>(q.size()), rg / rg0};
}

TEST(Cohesion, WetClusterStaysBoundAndDryOneDisperses) {
  const Spread wet = run_cluster(true), dry = run_cluster(false);
  RecordProperty("wet_gyration_gain", std::to_string(wet.gyration_gain));
  RecordProperty("dry_gyration_gain", std::to_string(dry.gyration_gain));
  RecordProperty("dry_escaped", std::to_string(dry.escaped));
  EXPECT_EQ(wet.escaped, 0.0) << "no particle escapes the wet cluster";
  EXPECT_LT(wet.gyration_gain, 1.02) << "the wet cluster holds its size";
  EXPECT_GT(dry.gyration_gain, 1.1) << "the dry cluster spreads under the same agitation";
  EXPECT_GT(dry.escaped, 0.0);
}

}  // namespace
}  // namespace agglo

namespace agglo {
namespace {

TEST(CapillaryOfBond, AgreesWithEquations2To4WrittenOut) {
  // The kernel's form (no cube root) against eq. 2-4 evaluated literally.
  const double kappa = 0.45, c = 0.9;
  for (double theta : {0.0, 0.3})
    for (double rj : {5e-6, 2.5e-6, 1e-6}) {
      const double ri = 5e-6, v = 0.006 * std::numbers::pi / 6 * 1e-15;
      const double h_max = (1 + theta / 2) * std::cbrt(v);
      const double r = std::max(ri / rj, rj / ri), rh = 2 * ri * rj / (ri + rj);
      const double lambda = c / std::sqrt(r) * std::sqrt(v / rh);
      for (double f : {-0.01, 0.0, 0.2, 0.5, 0.9, 0.999, 1.001, 2.0}) {
        const double h = f * h_max;
        const double expected = h < 0        ? -kappa * std::sqrt(ri * rj)
                                : h <= h_max ? -kappa * std::sqrt(ri * rj) * std::exp(-h / lambda)
                                             : 0.0;
        ContactParams params;
        params.kappa = kappa;
        params.laws.set(kLambdaPrefactor, c);
        const double force =
            bridge_force<RichefeuBridge>(RichefeuBridge::constants(params, ri, rj), h, v, theta);
        EXPECT_NEAR(force, expected, 1e-13 * kappa * ri)
            << "theta " << theta << " rj " << rj << " h/h_max " << f;
      }
    }
}

}  // namespace
}  // namespace agglo

namespace agglo {
namespace {

TEST(LiquidAcrossRebuilds, ABondTheListDropsStaysOnItsParticlesAsFilms) {
  // With updates far apart a separating pair outruns its rupture check and leaves the list at a
  // rebuild: its liquid must stay in the audit, as films in the ratio of the radii.
  ParticleStore p;
  p.add(0, {0, 0, 0}, 5e-6, 2600);
  p.add(1, {8e-6 + 1e-8, 0, 0}, 3e-6, 2600);
  ContactParams c;
  c.friction = 0.0;  // frictionless, as before the defaults came from Config
  c.kappa = 0.45;
  const double total = liquid_volume(p, 0.018);
  Simulation sim(std::move(p), c, 1e-9, 0.5e-6);
  LiquidParams lp;
  lp.mode = LiquidMode::local;
  lp.total_volume = total;
  lp.update_every = 100000;
  sim.activate_liquid(lp);
  ASSERT_DOUBLE_EQ(sim.pair_state().bond_volume[0], total);
  sim.particles().set_velocity(1, {20.0, 0, 0});  // 20 nm a step: out of range within 1000 steps
  sim.run(2000);
  EXPECT_EQ(sim.pairs().size(), 0u);
  EXPECT_EQ(sim.lost_bonds(), 1u);
  EXPECT_NEAR(sim.liquid()->free_liquid()[0], total * 5.0 / 8.0, 1e-15 * total);
  EXPECT_NEAR(sim.liquid()->free_liquid()[1], total * 3.0 / 8.0, 1e-15 * total);
  EXPECT_LT(sim.liquid()->audit(sim), 1e-15);
}

}  // namespace
}  // namespace agglo
