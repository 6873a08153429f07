#include "agglo/engine/cells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace agglo {

void CellGrid::build(const ParticleStore& p, double min_cell_edge) {
  const std::size_t n = p.size();
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest(),
                  std::numeric_limits<double>::lowest()};
  for (std::size_t i = 0; i < n; ++i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
  }
  if (n == 0) lo[0] = lo[1] = lo[2] = hi[0] = hi[1] = hi[2] = 0.0;

  edge_ = min_cell_edge;
  const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
  auto count = [&](double edge, int d) {
    return std::max(1.0, std::floor((hi[d] - lo[d]) / edge) + 1.0);
  };
  while (count(edge_, 0) * count(edge_, 1) * count(edge_, 2) > max_cells)
    edge_ *= 1.25;
  nx_ = static_cast<int>(count(edge_, 0));
  ny_ = static_cast<int>(count(edge_, 1));
  nz_ = static_cast<int>(count(edge_, 2));

  coord_.resize(3 * n);
  start_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_ + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double c[3] = {p.x[i], p.y[i], p.z[i]};
    const int dims[3] = {nx_, ny_, nz_};
    for (int d = 0; d < 3; ++d)
      coord_[3 * i + d] = std::clamp(static_cast<int>((c[d] - lo[d]) / edge_), 0, dims[d] - 1);
    ++start_[cell_index(cx(i), cy(i), cz(i)) + 1];
  }
  for (std::size_t c = 1; c < start_.size(); ++c)
    start_[c] += start_[c - 1];
  members_.resize(n);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    members_[fill[cell_index(cx(i), cy(i), cz(i))]++] = static_cast<int>(i);
}

std::vector<std::size_t> cell_order(const ParticleStore& particles, double cell_edge) {
  CellGrid grid;
  grid.build(particles, cell_edge);
  return {grid.members().begin(), grid.members().end()};
}

}  // namespace agglo
