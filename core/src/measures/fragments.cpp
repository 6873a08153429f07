#include "agglo/measures/fragments.hpp"

#include <numeric>

namespace agglo {

namespace {

// Union-find with path halving; a root is the smallest index of its set, so the sets do not
// depend on the order in which the edges join them.
struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent[b] = a;
  }
  std::vector<std::size_t> parent;
};

}  // namespace

std::size_t Fragments::fines() const {
  std::size_t n = 0;
  for (const std::size_t p : particles)
    n += p == 1;
  return n;
}

std::size_t Fragments::largest() const {
  std::size_t best = 0;
  for (std::size_t f = 1; f < mass.size(); ++f)
    if (mass[f] > mass[best]) best = f;
  return best;
}

double Fragments::largest_mass_fraction() const {
  if (mass.empty()) return 0.0;
  double total = 0.0;
  for (const double m : mass)
    total += m;  // in fragment order: the same sum every time
  return total > 0.0 ? mass[largest()] / total : 0.0;
}

Fragments connected_components(std::size_t count, const std::vector<std::pair<int, int>>& edges,
                               const std::vector<double>& mass) {
  DisjointSets sets(count);
  for (const auto& [i, j] : edges)
    sets.join(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  Fragments f;
  f.of.assign(count, -1);
  std::vector<int> id_of_root(count, -1);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t root = sets.find(i);
    if (id_of_root[root] < 0) {
      id_of_root[root] = static_cast<int>(f.mass.size());
      f.mass.push_back(0.0);
      f.particles.push_back(0);
    }
    const int id = id_of_root[root];
    f.of[i] = id;
    f.mass[id] += mass[i];
    ++f.particles[id];
  }
  return f;
}

Fragments find_fragments(const ParticleStore& particles, const PairList& pairs,
                         const PairState& state, const PairForces& forces) {
  std::vector<std::pair<int, int>> edges;
  for (std::size_t p = 0; p < pairs.size(); ++p)
    if (state.bond_volume[p] > 0.0 || forces.gap[p] < 0.0)
      edges.emplace_back(pairs.first[p], pairs.second[p]);
  std::vector<double> mass(particles.size());
  for (std::size_t i = 0; i < particles.size(); ++i)
    mass[i] = particles.mass(i);
  return connected_components(particles.size(), edges, mass);
}

std::string_view fragmentation_regime(double f) {
  if (f >= 0.9) return "minor deformation";
  if (f >= 0.5) return "minor fragmentation";
  if (f >= 0.1) return "major fragmentation";
  return "disintegration";
}

}  // namespace agglo
