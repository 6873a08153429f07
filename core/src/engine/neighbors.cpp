#include "agglo/engine/neighbors.hpp"

#include <algorithm>
#include <cmath>

namespace agglo {

void PairList::build(const ParticleStore& p, double range, double skin) {
  range_ = range;
  skin_ = skin;
  ++builds_;
  const std::size_t n = p.size();
  const double reach = range + skin;
  grid_.build(p, 2.0 * p.max_radius() + reach);

  // Each particle's partners j > i, found in its 27 surrounding cells and sorted; rows are then
  // concatenated in particle order, so the list does not depend on the thread count.
  std::vector<std::vector<int>> rows(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<int>& row = rows[i];
    const int ci = grid_.cx(i), cj = grid_.cy(i), ck = grid_.cz(i);
    for (int dz = -1; dz <= 1; ++dz) {
      const int kz = ck + dz;
      if (kz < 0 || kz >= grid_.nz()) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int ky = cj + dy;
        if (ky < 0 || ky >= grid_.ny()) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          const int kx = ci + dx;
          if (kx < 0 || kx >= grid_.nx()) continue;
          const std::size_t c = grid_.cell_index(kx, ky, kz);
          for (int m = grid_.begin(c); m < grid_.end(c); ++m) {
            const int j = grid_.members()[m];
            if (j <= static_cast<int>(i)) continue;
            const double ddx = p.x[j] - p.x[i], ddy = p.y[j] - p.y[i], ddz = p.z[j] - p.z[i];
            const double cutoff = p.radius[i] + p.radius[j] + reach;
            if (ddx * ddx + ddy * ddy + ddz * ddz < cutoff * cutoff) row.push_back(j);
          }
        }
      }
    }
    std::sort(row.begin(), row.end());
  }

  std::size_t total = 0;
  for (const auto& row : rows)
    total += row.size();
  first.resize(total);
  second.resize(total);
  std::size_t at = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int j : rows[i]) {
      first[at] = static_cast<int>(i);
      second[at] = j;
      ++at;
    }
  }
  build_gather(n);
  ref_x_.assign(p.x.begin(), p.x.end());
  ref_y_.assign(p.y.begin(), p.y.end());
  ref_z_.assign(p.z.begin(), p.z.end());
}

void PairList::build_gather(std::size_t n) {
  gather_start.assign(n + 1, 0);
  for (std::size_t q = 0; q < first.size(); ++q) {
    ++gather_start[first[q] + 1];
    ++gather_start[second[q] + 1];
  }
  for (std::size_t i = 1; i <= n; ++i)
    gather_start[i] += gather_start[i - 1];
  gather_pair.resize(2 * first.size());
  gather_side.resize(2 * first.size());
  std::vector<int> fill(gather_start.begin(), gather_start.end() - 1);
  // Pairs are visited in ascending order, so each particle's entries come out ascending.
  for (std::size_t q = 0; q < first.size(); ++q) {
    const int a = fill[first[q]]++;
    gather_pair[a] = static_cast<int>(q);
    gather_side[a] = 0;
    const int b = fill[second[q]]++;
    gather_pair[b] = static_cast<int>(q);
    gather_side[b] = 1;
  }
}

bool PairList::needs_rebuild(const ParticleStore& p) const {
  const std::size_t n = p.size();
  if (!has_reference(n)) return true;
  bool exceeded = false;
#pragma omp parallel for schedule(static) reduction(|| : exceeded)
  for (std::size_t i = 0; i < n; ++i)
    exceeded = exceeded || moved_too_far(i, p.x[i], p.y[i], p.z[i]);
  return exceeded;
}

}  // namespace agglo
