#pragma once
// The capillary bridge laws a run can choose (capillary.law). Adding one: a file beside these
// (bridge.hpp says what it defines) and its name in the list below.
#include <cstddef>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "agglo/laws/bridge_richefeu.hpp"
#include "agglo/laws/bridge_willett.hpp"
#include "agglo/laws/law_list.hpp"

namespace agglo {

using BridgeLaws = std::tuple<RichefeuBridge, WillettBridge>;

inline constexpr std::size_t kBridgeLawCount = std::tuple_size_v<BridgeLaws>;

inline std::vector<std::string> bridge_law_names() {
  return law_names<BridgeLaws>();
}

// The index of the law called `name`, or kBridgeLawCount for none.
inline std::size_t bridge_law_index(std::string_view name) {
  return law_index<BridgeLaws>(name);
}

// Calls f(Law{}) with the bridge law of index `law` (law_list.hpp's with_law).
template <class F>
void with_bridge_law(std::size_t law, F&& f) {
  with_law<BridgeLaws>(law, static_cast<F&&>(f));
}

}  // namespace agglo
