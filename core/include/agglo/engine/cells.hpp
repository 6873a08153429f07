#pragma once
// Linked-cell binning over the particles' bounding box. Particles are listed cell by cell, and in
// increasing index within a cell (a counting sort), so every traversal is in a fixed order.
#include <cstddef>
#include <vector>

#include "agglo/engine/particles.hpp"

namespace agglo {

class CellGrid {
 public:
  // Bins the particles into cubic cells of edge >= min_cell_edge (m). The edge grows when the box
  // would need more than about 8 cells a particle (a dispersing cloud), to bound memory.
  void build(const ParticleStore& particles, double min_cell_edge);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  double cell_edge() const { return edge_; }
  std::size_t cell_count() const { return start_.empty() ? 0 : start_.size() - 1; }
  std::size_t cell_index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * ny_ + cy) * nx_ + cx;
  }
  // Cell coordinates of particle i (as binned).
  int cx(std::size_t i) const { return coord_[3 * i]; }
  int cy(std::size_t i) const { return coord_[3 * i + 1]; }
  int cz(std::size_t i) const { return coord_[3 * i + 2]; }
  // The particles of cell c: members()[begin(c) .. end(c)).
  int begin(std::size_t c) const { return start_[c]; }
  int end(std::size_t c) const { return start_[c + 1]; }
  const std::vector<int>& members() const { return members_; }

 private:
  int nx_ = 0, ny_ = 0, nz_ = 0;
  double edge_ = 0;
  std::vector<int> start_;    // CSR offsets, cell_count()+1
  std::vector<int> members_;  // particle indices, cell-major
  std::vector<int> coord_;    // 3 per particle
};

// A permutation that puts particles in cell order (x fastest): applied once when a scene is set
// up, so that neighbours in space are neighbours in memory.
std::vector<std::size_t> cell_order(const ParticleStore& particles, double cell_edge);

}  // namespace agglo
