// Fragments (measures/fragments.hpp) against a brute-force oracle: breadth-first search over an
// adjacency matrix on random graphs, and a scene whose components are known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <random>
#include <utility>
#include <vector>

#include "agglo/engine/contacts.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/measures/fragments.hpp"

namespace agglo {
namespace {

// The oracle: components by breadth-first search from each unvisited particle in index order, so
// ids are numbered by their smallest particle, as find_fragments promises; masses summed in
// ascending particle order.
Fragments oracle(std::size_t n, const std::vector<std::pair<int, int>>& edges,
                 const std::vector<double>& mass) {
  std::vector<std::vector<bool>> adjacent(n, std::vector<bool>(n, false));
  for (const auto& [i, j] : edges)
    adjacent[i][j] = adjacent[j][i] = true;
  Fragments f;
  f.of.assign(n, -1);
  for (std::size_t start = 0; start < n; ++start) {
    if (f.of[start] >= 0) continue;
    const int id = static_cast<int>(f.mass.size());
    f.mass.push_back(0.0);
    f.particles.push_back(0);
    std::queue<std::size_t> todo;
    todo.push(start);
    f.of[start] = id;
    while (!todo.empty()) {
      const std::size_t i = todo.front();
      todo.pop();
      for (std::size_t j = 0; j < n; ++j)
        if (adjacent[i][j] && f.of[j] < 0) {
          f.of[j] = id;
          todo.push(j);
        }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    f.mass[f.of[i]] += mass[i];
    ++f.particles[f.of[i]];
  }
  return f;
}

TEST(Fragments, EqualABreadthFirstOracleOnRandomGraphs) {
  std::mt19937_64 rng(20261223);
  for (const double edges_per_particle : {0.0, 0.3, 0.6, 1.0, 1.5, 3.0}) {
    SCOPED_TRACE(edges_per_particle);
    const std::size_t n = 300;
    std::vector<double> mass(n);
    std::uniform_real_distribution<double> m(1e-15, 1e-12);
    for (double& v : mass)
      v = m(rng);
    std::uniform_int_distribution<int> pick(0, static_cast<int>(n) - 1);
    std::vector<std::pair<int, int>> edges;
    for (std::size_t e = 0; e < static_cast<std::size_t>(edges_per_particle * n); ++e) {
      const int i = pick(rng), j = pick(rng);
      if (i != j) edges.emplace_back(std::min(i, j), std::max(i, j));
    }
    const Fragments got = connected_components(n, edges, mass);
    const Fragments want = oracle(n, edges, mass);
    EXPECT_EQ(got.of, want.of);
    EXPECT_EQ(got.particles, want.particles);
    EXPECT_EQ(got.mass, want.mass);  // the same sums in the same order: equal to the bit
    std::size_t fines = 0, heaviest = 0;
    double total = 0;
    for (std::size_t k = 0; k < want.count(); ++k) {
      fines += want.particles[k] == 1;
      if (want.mass[k] > want.mass[heaviest]) heaviest = k;
      total += want.mass[k];
    }
    EXPECT_EQ(got.fines(), fines);
    EXPECT_EQ(got.largest(), heaviest);
    EXPECT_DOUBLE_EQ(got.largest_mass_fraction(), want.mass[heaviest] / total);
  }
}

TEST(Fragments, NoEdgesAreAllFinesAndOneChainIsOneFragment) {
  const std::vector<double> mass = {1.0, 2.0, 3.0, 4.0};
  const Fragments apart = connected_components(4, {}, mass);
  EXPECT_EQ(apart.count(), 4u);
  EXPECT_EQ(apart.fines(), 4u);
  EXPECT_EQ(apart.largest(), 3u);
  EXPECT_DOUBLE_EQ(apart.largest_mass_fraction(), 0.4);
  const Fragments chain = connected_components(4, {{2, 3}, {0, 1}, {1, 2}}, mass);
  EXPECT_EQ(chain.count(), 1u);
  EXPECT_EQ(chain.fines(), 0u);
  EXPECT_EQ(chain.of, (std::vector<int>{0, 0, 0, 0}));
  EXPECT_DOUBLE_EQ(chain.largest_mass_fraction(), 1.0);
  EXPECT_EQ(connected_components(0, {}, {}).largest_mass_fraction(), 0.0);
}

// Three groups of 5 µm spheres: A, three touching in a row; B, two apart by 0.2 µm and held by a
// bridge; C, one alone. And D: two spheres apart by 0.2 µm without a bridge, which are two fines.
TEST(Fragments, BondsAndContactsJoinAScenesParticlesButNotANearMissWithoutLiquid) {
  const double r = 5e-6, overlap = 1e-8, gap = 2e-7;
  ParticleStore p;
  p.add(0, {0, 0, 0}, r, 2600);  // A
  p.add(1, {2 * r - overlap, 0, 0}, r, 2600);
  p.add(2, {4 * r - 2 * overlap, 0, 0}, r, 2600);
  p.add(3, {0, 100e-6, 0}, r, 2600);  // B
  p.add(4, {2 * r + gap, 100e-6, 0}, r, 2600);
  p.add(5, {0, 0, 100e-6}, r, 2600);            // C
  p.add(6, {100e-6, 100e-6, 100e-6}, r, 2600);  // D
  p.add(7, {100e-6 + 2 * r + gap, 100e-6, 100e-6}, r, 2600);
  PairList pairs;
  pairs.build(p, 2 * gap, 1e-7);
  PairState state;
  state.reset(pairs.size());
  PairForces forces;
  forces.resize(pairs.size(), p.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int i = pairs.first[k], j = pairs.second[k];
    forces.gap[k] = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i], p.z[j] - p.z[i]) - 2 * r;
    if (i == 3 && j == 4) state.bond_volume[k] = 1e-18;
  }
  const Fragments f = find_fragments(p, pairs, state, forces);
  EXPECT_EQ(f.of, (std::vector<int>{0, 0, 0, 1, 1, 2, 3, 4}));
  EXPECT_EQ(f.particles, (std::vector<std::size_t>{3, 2, 1, 1, 1}));
  EXPECT_EQ(f.fines(), 3u);
  EXPECT_EQ(f.largest(), 0u);
  EXPECT_DOUBLE_EQ(f.largest_mass_fraction(), 3.0 / 8.0);
}

TEST(Fragments, RegimesByTheLargestFragment) {
  EXPECT_EQ(fragmentation_regime(1.0), "minor deformation");
  EXPECT_EQ(fragmentation_regime(0.9), "minor deformation");
  EXPECT_EQ(fragmentation_regime(0.8999), "minor fragmentation");
  EXPECT_EQ(fragmentation_regime(0.5), "minor fragmentation");
  EXPECT_EQ(fragmentation_regime(0.4999), "major fragmentation");
  EXPECT_EQ(fragmentation_regime(0.1), "major fragmentation");
  EXPECT_EQ(fragmentation_regime(0.0999), "disintegration");
  EXPECT_EQ(fragmentation_regime(0.0), "disintegration");
}

}  // namespace
}  // namespace agglo
