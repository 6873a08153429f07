#pragma once
// Finding overlapping spheres in a particle set with the cell grid (O(n), not O(n^2)): for file
// checks (io/xyzr.hpp) and for tests of placements.
#include <cstddef>
#include <optional>

#include "agglo/engine/particles.hpp"

namespace agglo {

struct Overlap {
  std::size_t first = 0, second = 0;  // particle indices, first < second
  double depth = 0;                   // R_i + R_j - |x_j - x_i| (m)
};

// The pair whose overlap exceeds `relative_tolerance` times the smaller radius and whose second
// particle comes earliest in index order (the first partner by index among its pairs): the pair a
// reader meets first going through a file. None when no pair overlaps that much.
std::optional<Overlap> first_overlap(const ParticleStore& particles, double relative_tolerance);

}  // namespace agglo
