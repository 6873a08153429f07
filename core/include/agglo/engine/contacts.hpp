#pragma once
// Per-pair state that must outlive a pair-list rebuild: the tangential spring xi and the liquid
// bond volume. It is stored alongside the pair list (entry p belongs to pair p) and carried to a
// new list by a sorted merge of pair keys, O(pairs).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "agglo/base/aligned.hpp"
#include "agglo/engine/neighbors.hpp"

namespace agglo {

struct PairState {
  AlignedVector<double> spring_x, spring_y, spring_z;  // tangential spring xi (m)
  AlignedVector<double> bond_volume;                   // liquid bridge volume V_b (m^3); 0: none

  std::size_t size() const { return bond_volume.size(); }
  void reset(std::size_t pairs);  // all springs and bonds zero

  struct CarryReport {
    std::size_t carried = 0;       // pairs whose state moved to the new list
    std::size_t lost_springs = 0;  // pairs with a spring that the new list no longer holds
    std::size_t lost_bonds = 0;    // ... with a bond: must stay 0 (the cutoff covers h_max)
    double lost_bond_volume = 0;   // (m^3)
    struct LostBond {
      int first, second;  // particle indices
      double volume;      // (m^3)
    };
    std::vector<LostBond> lost;  // the bonds themselves, in key order
  };
  // Moves the state of the pairs listed by old_keys (ascending) onto new_list; pairs new to the
  // list start with no spring and no bond.
  CarryReport carry_over(const std::vector<std::uint64_t>& old_keys, const PairList& new_list);
};

// The keys of a list's pairs, ascending (the list is sorted by them).
std::vector<std::uint64_t> pair_keys(const PairList& list);

}  // namespace agglo
