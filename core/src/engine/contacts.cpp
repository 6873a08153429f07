#include "agglo/engine/contacts.hpp"

namespace agglo {

void PairState::reset(std::size_t pairs) {
  spring_x.assign(pairs, 0.0);
  spring_y.assign(pairs, 0.0);
  spring_z.assign(pairs, 0.0);
  bond_volume.assign(pairs, 0.0);
}

std::vector<std::uint64_t> pair_keys(const PairList& list) {
  std::vector<std::uint64_t> keys(list.size());
  for (std::size_t p = 0; p < list.size(); ++p)
    keys[p] = list.key(p);
  return keys;
}

PairState::CarryReport PairState::carry_over(const std::vector<std::uint64_t>& old_keys,
                                             const PairList& new_list) {
  PairState next;
  next.reset(new_list.size());
  CarryReport report;
  std::size_t a = 0;
  const std::size_t n_old = old_keys.size();
  auto drop = [&](std::size_t old) {
    if (spring_x[old] != 0.0 || spring_y[old] != 0.0 || spring_z[old] != 0.0) ++report.lost_springs;
    if (bond_volume[old] > 0.0) {
      ++report.lost_bonds;
      report.lost_bond_volume += bond_volume[old];
      report.lost.push_back({static_cast<int>(old_keys[old] >> 32),
                             static_cast<int>(old_keys[old] & 0xffffffffu), bond_volume[old]});
    }
  };
  for (std::size_t b = 0; b < new_list.size(); ++b) {
    const std::uint64_t k = new_list.key(b);
    while (a < n_old && old_keys[a] < k)
      drop(a++);
    if (a < n_old && old_keys[a] == k) {
      next.spring_x[b] = spring_x[a];
      next.spring_y[b] = spring_y[a];
      next.spring_z[b] = spring_z[a];
      next.bond_volume[b] = bond_volume[a];
      ++report.carried;
      ++a;
    }
  }
  while (a < n_old)
    drop(a++);
  *this = std::move(next);
  return report;
}

}  // namespace agglo
