#include "agglo/experiments/overlap.hpp"

#include <algorithm>

#include "agglo/engine/cells.hpp"

namespace agglo {

std::optional<Overlap> first_overlap(const ParticleStore& p, double relative_tolerance) {
  const std::size_t n = p.size();
  if (n < 2) return std::nullopt;
  // Overlapping centres are closer than 2 r_max: such pairs sit in the same or adjacent cells.
  CellGrid grid;
  grid.build(p, 2.0 * p.max_radius());
  const auto& members = grid.members();
  for (std::size_t j = 0; j < n; ++j) {
    std::optional<Overlap> found;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int cx = grid.cx(j) + dx, cy = grid.cy(j) + dy, cz = grid.cz(j) + dz;
          if (cx < 0 || cy < 0 || cz < 0 || cx >= grid.nx() || cy >= grid.ny() || cz >= grid.nz())
            continue;
          const std::size_t c = grid.cell_index(cx, cy, cz);
          for (int m = grid.begin(c); m < grid.end(c); ++m) {
            const auto i = static_cast<std::size_t>(members[m]);
            if (i >= j || (found && i >= found->first)) continue;
            const double ddx = p.x[j] - p.x[i], ddy = p.y[j] - p.y[i], ddz = p.z[j] - p.z[i];
            const double reach =
                p.radius[i] + p.radius[j] - relative_tolerance * std::min(p.radius[i], p.radius[j]);
            if (reach > 0.0 && ddx * ddx + ddy * ddy + ddz * ddz < reach * reach)
              found =
                  Overlap{i, j, p.radius[i] + p.radius[j] - norm(p.position(j) - p.position(i))};
          }
        }
    if (found) return found;
  }
  return std::nullopt;
}

}  // namespace agglo
