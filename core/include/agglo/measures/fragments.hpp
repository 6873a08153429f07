#pragma once
// Fragments of a granule (docs/model.md#impact-test): the connected components of the graph whose
// vertices are the particles and whose edges are the pairs that hold a liquid bond or touch
// (h < 0), sized by mass. A fragment of one particle is a fine. Found by union-find over the pair
// list, serially and in pair order, and numbered by their smallest particle index, so the same
// scene gives the same ids on every thread count and machine.
#include <cstddef>
#include <string_view>
#include <utility>
#include <vector>

#include "agglo/engine/contacts.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {

struct Fragments {
  std::vector<int> of;                 // fragment id of each particle, 0 .. count() - 1
  std::vector<std::size_t> particles;  // particles in each fragment
  std::vector<double> mass;            // mass of each fragment (kg)

  std::size_t count() const { return mass.size(); }
  std::size_t fines() const;             // fragments of a single particle
  std::size_t largest() const;           // id of the heaviest (the smallest id among equals)
  double largest_mass_fraction() const;  // its mass over all the mass (0 when empty)
};

// The components of `count` particles joined by `edges` (pairs of particle indices), each
// particle weighing mass[i].
Fragments connected_components(std::size_t count, const std::vector<std::pair<int, int>>& edges,
                               const std::vector<double>& mass);

// The fragments of a scene: the pairs of `pairs` whose bond volume is positive or whose gap (from
// the last force phase) is negative. `state` and `forces` are indexed like `pairs`.
Fragments find_fragments(const ParticleStore& particles, const PairList& pairs,
                         const PairState& state, const PairForces& forces);

// The regime of an impact by the largest fragment's mass fraction f: "minor deformation"
// (f >= 0.9), "minor fragmentation" ([0.5, 0.9)), "major fragmentation" ([0.1, 0.5)),
// "disintegration" (< 0.1).
std::string_view fragmentation_regime(double largest_mass_fraction);

}  // namespace agglo
