// The Verlet pair list against a brute-force O(N^2) oracle, the skin's guarantee, the gather lists,
// and the carrying of contact state across rebuilds (PairState::carry_over) against a std::map.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "agglo/engine/contacts.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {
namespace {

constexpr double kDensity = 2600.0;

// n spheres with radii uniform in [r_max / size_ratio, r_max], centres uniform in a cube whose
// edge gives the requested solid volume fraction (overlaps allowed: the list must not care).
ParticleStore random_cloud(std::size_t n, double size_ratio, double solid_fraction,
                           std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double r_max = 5e-6, r_min = r_max / size_ratio;
  std::uniform_real_distribution<double> ur(r_min, r_max);
  std::vector<double> radii(n);
  double solid = 0.0;
  for (double& r : radii) {
    r = ur(rng);
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  const double edge = std::cbrt(solid / solid_fraction);
  std::uniform_real_distribution<double> ux(-0.5 * edge, 0.5 * edge);
  ParticleStore p;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x{ux(rng), ux(rng), ux(rng)};
    p.add(static_cast<std::int64_t>(i), x, radii[i], kDensity);
  }
  return p;
}

double gap(const ParticleStore& p, std::size_t i, std::size_t j) {
  const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
  return std::sqrt(dx * dx + dy * dy + dz * dz) - p.radius[i] - p.radius[j];
}

// Compares the list with the brute-force search over all i < j. Pairs whose gap lies within a
// relative 1e-12 of the cutoff may go either way (the list compares squared distances); there
// should be none in random sets, and the count is checked.
void expect_matches_brute_force(const ParticleStore& p, const PairList& list, double reach) {
  const std::size_t n = p.size();
  ASSERT_EQ(list.first.size(), list.second.size());
  std::set<std::pair<int, int>> listed;
  for (std::size_t q = 0; q < list.size(); ++q) {
    const int i = list.first[q], j = list.second[q];
    ASSERT_GE(i, 0);
    ASSERT_LT(i, j) << "pair " << q;
    ASSERT_LT(static_cast<std::size_t>(j), n);
    if (q > 0) {
      // Sorted by (first, second), hence no duplicates either.
      ASSERT_LT(std::pair(list.first[q - 1], list.second[q - 1]), std::pair(i, j)) << "pair " << q;
    }
    listed.insert({i, j});
  }
  const double eps = 1e-12 * (reach + 2.0 * p.max_radius());
  std::size_t expected = 0, ambiguous = 0, missing = 0, extra = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double h = gap(p, i, j);
      const bool in = listed.count({static_cast<int>(i), static_cast<int>(j)}) != 0;
      if (std::abs(h - reach) <= eps) {
        ++ambiguous;
        if (in) ++expected;
        continue;
      }
      if (h < reach) {
        ++expected;
        if (!in) {
          ++missing;
          if (missing < 5) ADD_FAILURE() << "missing pair " << i << "-" << j << " gap " << h;
        }
      } else if (in) {
        ++extra;
        if (extra < 5) ADD_FAILURE() << "extra pair " << i << "-" << j << " gap " << h;
      }
    }
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(extra, 0u);
  EXPECT_EQ(list.size(), expected);
  EXPECT_EQ(ambiguous, 0u);
}

// Each particle's gather entries are exactly the pairs that hold it, ascending, with side 0 when
// it is the pair's first particle and 1 when it is the second.
void expect_gather_consistent(const ParticleStore& p, const PairList& list) {
  const std::size_t n = p.size();
  std::vector<std::vector<std::pair<int, int>>> expected(n);  // (pair, side)
  for (std::size_t q = 0; q < list.size(); ++q) {
    expected[list.first[q]].push_back({static_cast<int>(q), 0});
    expected[list.second[q]].push_back({static_cast<int>(q), 1});
  }
  ASSERT_EQ(list.gather_start.size(), n + 1);
  ASSERT_EQ(list.gather_start[0], 0);
  ASSERT_EQ(static_cast<std::size_t>(list.gather_start[n]), 2 * list.size());
  ASSERT_EQ(list.gather_pair.size(), 2 * list.size());
  ASSERT_EQ(list.gather_side.size(), 2 * list.size());
  for (std::size_t i = 0; i < n; ++i) {
    const int b = list.gather_start[i], e = list.gather_start[i + 1];
    ASSERT_LE(b, e);
    std::vector<std::pair<int, int>> got;
    for (int k = b; k < e; ++k)
      got.push_back({list.gather_pair[k], list.gather_side[k]});
    // Built by visiting pairs in order, the expected entries are already ascending.
    ASSERT_EQ(got, expected[i]) << "particle " << i;
  }
}

struct CloudCase {
  const char* name;
  std::size_t n;
  double size_ratio;
  double solid_fraction;
};

const CloudCase kClouds[] = {
    {"mono-dense", 1500, 1.0, 0.35},   {"ratio2-dense", 2000, 2.0, 0.35},
    {"ratio5-dense", 2000, 5.0, 0.30}, {"ratio2-moderate", 600, 2.0, 0.15},
    {"ratio5-sparse", 300, 5.0, 0.01}, {"ratio2-very-sparse", 300, 2.0, 1e-4},
    {"mono-small", 200, 1.0, 0.4},
};

TEST(PairList, MatchesBruteForceSearch) {
  std::uint64_t seed = 1;
  for (const CloudCase& c : kClouds) {
    const ParticleStore p = random_cloud(c.n, c.size_ratio, c.solid_fraction, seed++);
    const double skin = 0.2 * p.min_radius();
    // Dry (range 0) and wet (range = h_max ~ 0.15 d_max).
    for (double range : {0.0, 1.5e-6}) {
      SCOPED_TRACE(::testing::Message() << c.name << ", range " << range);
      PairList list;
      list.build(p, range, skin);
      EXPECT_EQ(list.range(), range);
      EXPECT_EQ(list.skin(), skin);
      expect_matches_brute_force(p, list, range + skin);
      expect_gather_consistent(p, list);
      if (c.solid_fraction > 0.2) {
        EXPECT_GT(list.size(), c.n) << "a dense set has many pairs";
      }
    }
  }
}

TEST(PairList, DispersedCloudWithFarOutliers) {
  // A dense cluster and a few particles far away: the binning must coarsen (a dispersing cloud)
  // without missing any pair, including pairs among the outliers.
  ParticleStore p = random_cloud(800, 2.0, 0.3, 21);
  p.add(800, Vec3{1e-2, 0.0, 0.0}, 5e-6, kDensity);
  p.add(801, Vec3{1e-2 + 9.3e-6, 0.0, 0.0}, 4e-6, kDensity);  // gap 0.3 µm
  p.add(802, Vec3{-3e-3, 2e-3, 5e-3}, 2.5e-6, kDensity);
  p.add(803, Vec3{-3e-3, 2e-3, 5e-3 + 5.4e-6}, 2.5e-6, kDensity);  // gap 0.4 µm
  for (double range : {0.0, 1.5e-6}) {
    SCOPED_TRACE(::testing::Message() << "range " << range);
    PairList list;
    list.build(p, range, 0.2 * p.min_radius());
    expect_matches_brute_force(p, list, range + 0.2 * p.min_radius());
    expect_gather_consistent(p, list);
  }
}

TEST(PairList, EmptyAndSingleParticle) {
  ParticleStore one;
  one.add(0, Vec3{}, 5e-6, kDensity);
  PairList list;
  list.build(one, 0.0, 1e-6);
  EXPECT_EQ(list.size(), 0u);
  expect_gather_consistent(one, list);
  EXPECT_FALSE(list.needs_rebuild(one));
}

// Random displacement of length in [0, max_length), uniform direction.
Vec3 random_step(std::mt19937_64& rng, double max_length) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3 d{g(rng), g(rng), g(rng)};
  return (max_length * u(rng) / norm(d)) * d;
}

TEST(PairList, SkinCoversEveryPairWithinRangeUntilRebuild) {
  std::uint64_t seed = 100;
  for (const CloudCase& c : kClouds) {
    for (double range : {0.0, 1.5e-6}) {
      SCOPED_TRACE(::testing::Message() << c.name << ", range " << range);
      ParticleStore p = random_cloud(c.n, c.size_ratio, c.solid_fraction, seed++);
      const double skin = 0.2 * p.min_radius();
      PairList list;
      list.build(p, range, skin);
      const std::set<std::pair<int, int>> listed = [&] {
        std::set<std::pair<int, int>> s;
        for (std::size_t q = 0; q < list.size(); ++q)
          s.insert({list.first[q], list.second[q]});
        return s;
      }();

      // Several rounds of moves away from the reference positions, each below skin/2. Half the
      // particles move at almost exactly skin/2 (the worst case), the others less.
      std::mt19937_64 rng(seed);
      std::vector<Vec3> origin(p.size());
      for (std::size_t i = 0; i < p.size(); ++i)
        origin[i] = p.position(i);
      std::size_t checked = 0;
      for (int round = 0; round < 3; ++round) {
        for (std::size_t i = 0; i < p.size(); ++i) {
          Vec3 d = random_step(rng, 0.5 * skin);
          if (i % 2 == 0) d = ((0.5 - 1e-9) * skin / norm(d)) * d;
          p.set_position(i, origin[i] + d);
        }
        ASSERT_FALSE(list.needs_rebuild(p)) << "round " << round;
        std::size_t missing = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          for (std::size_t j = i + 1; j < p.size(); ++j) {
            if (gap(p, i, j) >= range) continue;
            ++checked;
            if (!listed.count({static_cast<int>(i), static_cast<int>(j)})) ++missing;
          }
        }
        EXPECT_EQ(missing, 0u) << "round " << round;
      }
      if (c.solid_fraction > 0.1) {
        EXPECT_GT(checked, 0u);
      }

      // One particle beyond skin/2 asks for a rebuild, whichever it is and whatever direction.
      for (std::size_t k : {std::size_t{0}, p.size() / 2, p.size() - 1}) {
        const Vec3 keep = p.position(k);
        p.set_position(k, origin[k] + Vec3{0.0, 0.0, -0.5 * skin * 1.0001});
        EXPECT_TRUE(list.needs_rebuild(p)) << "particle " << k;
        p.set_position(k, keep);
        EXPECT_FALSE(list.needs_rebuild(p));
      }
      // A non-finite position also asks for one.
      const Vec3 keep = p.position(1);
      p.set_position(1, Vec3{std::nan(""), 0.0, 0.0});
      EXPECT_TRUE(list.needs_rebuild(p));
      p.set_position(1, keep);
    }
  }
}

TEST(PairList, SkinGuaranteeForApproachingPair) {
  // The boundary case of the guarantee: two spheres moving straight at each other, each by just
  // under skin/2. Listed at a gap just below range + skin, they end just within range; not listed
  // (just beyond range + skin), they stay out of range. A little more and the list asks to be
  // rebuilt.
  const double r = 5e-6, skin = 1e-6, range = 1.5e-6;
  for (double start : {0.999, 1.001}) {  // initial gap: range + start * skin
    SCOPED_TRACE(::testing::Message() << "start " << start);
    ParticleStore p;
    p.add(0, Vec3{0.0, 0.0, 0.0}, r, kDensity);
    p.add(1, Vec3{2 * r + range + start * skin, 0.0, 0.0}, r, kDensity);
    PairList list;
    list.build(p, range, skin);
    const bool listed = list.size() == 1;
    EXPECT_EQ(listed, start < 1.0);
    for (double step : {0.4999, 0.501}) {
      p.set_position(0, Vec3{step * skin, 0.0, 0.0});
      p.set_position(1, Vec3{2 * r + range + start * skin - step * skin, 0.0, 0.0});
      const double h = gap(p, 0, 1);
      if (step < 0.5) {
        EXPECT_FALSE(list.needs_rebuild(p));
        EXPECT_EQ(h < range, start < 1.0) << "gap " << h;
        if (h < range) {
          EXPECT_TRUE(listed);
        }
      } else {
        EXPECT_LT(h, range);
        EXPECT_TRUE(list.needs_rebuild(p));
      }
    }
  }
}

TEST(PairState, CarryOverFollowsPairKeys) {
  ParticleStore p = random_cloud(1200, 2.0, 0.3, 77);
  const double skin = 0.2 * p.min_radius(), range = 1e-6;
  PairList old_list;
  old_list.build(p, range, skin);
  PairState state;
  state.reset(old_list.size());
  ASSERT_EQ(state.size(), old_list.size());
  for (std::size_t q = 0; q < state.size(); ++q) {
    ASSERT_EQ(state.spring_x[q], 0.0);
    ASSERT_EQ(state.bond_volume[q], 0.0);
  }

  // Springs on a third of the pairs, bonds on another third (some pairs carry both), each value
  // made from the pair's (i, j) so it can be checked wherever it lands.
  struct Entry {
    Vec3 spring;
    double bond = 0.0;
  };
  std::map<std::pair<int, int>, Entry> truth;
  for (std::size_t q = 0; q < old_list.size(); ++q) {
    const int i = old_list.first[q], j = old_list.second[q];
    Entry e;
    if (q % 3 != 2) e.spring = {1e-12 * i, -1e-12 * j, 1e-15 * (i + j + 1)};
    if (q % 3 != 0) e.bond = 1e-20 * (1 + i) + 1e-24 * j;
    if (q % 7 == 0) e.spring = {};  // some pairs carry only a bond or nothing
    state.spring_x[q] = e.spring.x;
    state.spring_y[q] = e.spring.y;
    state.spring_z[q] = e.spring.z;
    state.bond_volume[q] = e.bond;
    truth[{i, j}] = e;
  }

  const std::vector<std::uint64_t> keys = pair_keys(old_list);
  ASSERT_EQ(keys.size(), old_list.size());
  for (std::size_t q = 0; q < keys.size(); ++q) {
    EXPECT_EQ(keys[q], (static_cast<std::uint64_t>(old_list.first[q]) << 32) |
                           static_cast<std::uint64_t>(old_list.second[q]));
    if (q > 0) {
      EXPECT_LT(keys[q - 1], keys[q]);
    }
  }

  // Move the particles by up to 3 skins, so that many pairs leave and many join.
  std::mt19937_64 rng(5);
  for (std::size_t i = 0; i < p.size(); ++i)
    p.set_position(i, p.position(i) + random_step(rng, 3 * skin));
  PairList new_list;
  new_list.build(p, range, skin);
  const PairState::CarryReport report = state.carry_over(keys, new_list);
  ASSERT_EQ(state.size(), new_list.size());
  ASSERT_EQ(state.spring_x.size(), new_list.size());
  ASSERT_EQ(state.spring_y.size(), new_list.size());
  ASSERT_EQ(state.spring_z.size(), new_list.size());

  std::set<std::pair<int, int>> kept;
  std::size_t fresh = 0;
  for (std::size_t q = 0; q < new_list.size(); ++q) {
    const std::pair<int, int> key{new_list.first[q], new_list.second[q]};
    const auto it = truth.find(key);
    if (it == truth.end()) {
      ++fresh;
      EXPECT_EQ(state.spring_x[q], 0.0);
      EXPECT_EQ(state.spring_y[q], 0.0);
      EXPECT_EQ(state.spring_z[q], 0.0);
      EXPECT_EQ(state.bond_volume[q], 0.0);
    } else {
      kept.insert(key);
      EXPECT_EQ(state.spring_x[q], it->second.spring.x);
      EXPECT_EQ(state.spring_y[q], it->second.spring.y);
      EXPECT_EQ(state.spring_z[q], it->second.spring.z);
      EXPECT_EQ(state.bond_volume[q], it->second.bond);
    }
  }
  std::size_t lost_springs = 0, lost_bonds = 0;
  double lost_volume = 0.0;
  for (const auto& [key, e] : truth) {
    if (kept.count(key)) continue;
    if (norm2(e.spring) > 0.0) ++lost_springs;
    if (e.bond > 0.0) {
      ++lost_bonds;
      lost_volume += e.bond;
    }
  }
  // The test must exercise all three cases.
  EXPECT_GT(fresh, 50u);
  EXPECT_GT(kept.size(), 50u);
  EXPECT_GT(lost_springs, 20u);
  EXPECT_GT(lost_bonds, 20u);

  EXPECT_EQ(report.carried, kept.size());
  EXPECT_EQ(report.lost_springs, lost_springs);
  EXPECT_EQ(report.lost_bonds, lost_bonds);
  EXPECT_NEAR(report.lost_bond_volume, lost_volume, 1e-12 * lost_volume);
}

TEST(PairState, CarryOverOntoIdenticalAndEmptyLists) {
  ParticleStore p = random_cloud(300, 5.0, 0.3, 3);
  PairList list;
  list.build(p, 0.0, 0.2 * p.min_radius());
  ASSERT_GT(list.size(), 10u);
  PairState state;
  state.reset(list.size());
  for (std::size_t q = 0; q < list.size(); ++q) {
    state.spring_x[q] = 1e-10 * (q + 1);
    state.bond_volume[q] = 1e-19 * (q + 1);
  }
  // Rebuilt at the same positions: every entry stays where it is.
  PairList same;
  same.build(p, 0.0, 0.2 * p.min_radius());
  PairState::CarryReport r = state.carry_over(pair_keys(list), same);
  EXPECT_EQ(r.carried, list.size());
  EXPECT_EQ(r.lost_springs, 0u);
  EXPECT_EQ(r.lost_bonds, 0u);
  EXPECT_EQ(r.lost_bond_volume, 0.0);
  for (std::size_t q = 0; q < list.size(); ++q) {
    EXPECT_EQ(state.spring_x[q], 1e-10 * (q + 1));
    EXPECT_EQ(state.bond_volume[q], 1e-19 * (q + 1));
  }
  // Onto an empty list (the particles flew apart): everything is reported lost.
  ParticleStore apart;
  for (std::size_t i = 0; i < p.size(); ++i)
    apart.add(p.id[i], Vec3{1e-3 * static_cast<double>(i), 0.0, 0.0}, p.radius[i], kDensity);
  PairList none;
  none.build(apart, 0.0, 0.2 * apart.min_radius());
  ASSERT_EQ(none.size(), 0u);
  double volume = 0.0;
  for (std::size_t q = 0; q < list.size(); ++q)
    volume += 1e-19 * (q + 1);
  r = state.carry_over(pair_keys(list), none);
  EXPECT_EQ(r.carried, 0u);
  EXPECT_EQ(r.lost_springs, list.size());
  EXPECT_EQ(r.lost_bonds, list.size());
  EXPECT_NEAR(r.lost_bond_volume, volume, 1e-12 * volume);
  EXPECT_EQ(state.size(), 0u);
}

}  // namespace
}  // namespace agglo
