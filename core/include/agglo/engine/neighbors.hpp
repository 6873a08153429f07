#pragma once
// The Verlet pair list: every pair i < j whose surfaces are closer than range + skin, as a half
// list in CSR layout sorted by (i, j), plus the per-particle gather list the force sum walks.
// Rebuilt when a particle has moved more than skin/2 since the last build, so no pair within
// `range` is missed.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "agglo/base/aligned.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {

class PairList {
 public:
  // Lists the pairs with gap h = |x_j - x_i| - R_i - R_j < range + skin (m).
  // `range` is the longest interaction beyond contact (0 for dry grains, the largest rupture
  // distance for wet ones).
  void build(const ParticleStore& particles, double range, double skin);

  // True once some particle has moved more than skin/2 since the last build.
  bool needs_rebuild(const ParticleStore& particles) const;
  // The same test for one particle at (x, y, z), for loops that move the particles and ask at
  // once; valid while has_reference() for the store's size. A non-finite position asks too.
  bool has_reference(std::size_t particle_count) const { return ref_x_.size() == particle_count; }
  bool moved_too_far(std::size_t i, double x, double y, double z) const {
    const double dx = x - ref_x_[i], dy = y - ref_y_[i], dz = z - ref_z_[i];
    return !(dx * dx + dy * dy + dz * dz <= rebuild_distance2());
  }
  // The square of the distance from its build position past which a particle asks for a new
  // list: (skin/2)^2.
  double rebuild_distance2() const { return 0.25 * skin_ * skin_; }

  // The positions of the last build (m), from which the same list is built again (checkpoints).
  const AlignedVector<double>& reference_x() const { return ref_x_; }
  const AlignedVector<double>& reference_y() const { return ref_y_; }
  const AlignedVector<double>& reference_z() const { return ref_z_; }

  std::size_t size() const { return first.size(); }
  double range() const { return range_; }
  double skin() const { return skin_; }
  std::uint64_t builds() const { return builds_; }

  // Pair p joins first[p] < second[p]; pairs are sorted by (first, second).
  AlignedVector<int> first, second;
  // Pairs of particle i: pair indices gather_pair[gather_start[i] .. gather_start[i+1]), ascending;
  // gather_side says whether i is the pair's first (0) or second (1) particle.
  std::vector<int> gather_start, gather_pair;
  std::vector<std::uint8_t> gather_side;

  // A pair's key, ordered like the list: the contact state is carried across rebuilds by it.
  static std::uint64_t key(int i, int j) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
  }
  std::uint64_t key(std::size_t p) const { return key(first[p], second[p]); }

 private:
  void build_gather(std::size_t particle_count);

  double range_ = 0, skin_ = 0;
  std::uint64_t builds_ = 0;
  CellGrid grid_;
  AlignedVector<double> ref_x_, ref_y_, ref_z_;  // positions at the last build
};

}  // namespace agglo
