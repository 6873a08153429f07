#pragma once
// The capillary bridge laws a run can choose (capillary.law). Adding one: a file beside these
// (bridge.hpp says what it defines) and its name in the list below.
#include <cstddef>
#include <cstdlib>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/laws/bridge_willett.hpp"

namespace agglo {

using BridgeLaws = std::tuple<RichefeuBridge, WillettBridge>;

inline constexpr std::size_t kBridgeLawCount = std::tuple_size_v<BridgeLaws>;

// The laws' names, in the list's order (a law's index in it is what ContactParams and
// checkpoints hold).
inline std::vector<std::string> bridge_law_names() {
  return [&]<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<std::string>{std::string(std::tuple_element_t<I, BridgeLaws>::name)...};
  }
  (std::make_index_sequence<kBridgeLawCount>{});
}

// The index of the law called `name`, or kBridgeLawCount for none.
inline std::size_t bridge_law_index(std::string_view name) {
  const std::vector<std::string> names = bridge_law_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return kBridgeLawCount;
}

// Calls f(Law{}) with the law of index `law` (< kBridgeLawCount): the one runtime choice, made
// outside the loops, which f runs for that law's type. An index past the list is a programming
// error (ContactParams checks the name): it aborts rather than leave the forces uncomputed.
template <class F>
void with_bridge_law(std::size_t law, F&& f) {
  const bool found = [&]<std::size_t... I>(std::index_sequence<I...>) {
    return ((law == I ? (f(std::tuple_element_t<I, BridgeLaws>{}), true) : false) || ...);
  }
  (std::make_index_sequence<kBridgeLawCount>{});
  if (!found) std::abort();
}

}  // namespace agglo
