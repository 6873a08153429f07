#pragma once
// A list of laws (a std::tuple of law structs, each with a `name`) as a run chooses from it: the
// names, a name's index, and the one runtime dispatch from an index to the law's type. The bridge,
// normal, tangential and damping laws are each such a list (bridge_laws.hpp, contact_laws.hpp,
// damping_laws.hpp).
#include <cstddef>
#include <cstdlib>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

namespace agglo {

// The laws' names in the list's order (a law's index in it is what ContactParams and checkpoints
// hold).
template <class List>
std::vector<std::string> law_names() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<std::string>{std::string(std::tuple_element_t<I, List>::name)...};
  }
  (std::make_index_sequence<std::tuple_size_v<List>>{});
}

// The name of the law of index `law` (< the list's size).
template <class List>
std::string law_name(std::size_t law) {
  return law_names<List>().at(law);
}

// The index of the law called `name`, or the list's size for none.
template <class List>
std::size_t law_index(std::string_view name) {
  const std::vector<std::string> names = law_names<List>();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return i;
  return names.size();
}

// Calls f(Law{}) with the law of index `law`: the one runtime choice, made outside the loops,
// which f runs for that law's type. An index past the list is a programming error (ContactParams
// checks the names): it aborts rather than leave the forces uncomputed.
template <class List, class F>
void with_law(std::size_t law, F&& f) {
  const bool found = [&]<std::size_t... I>(std::index_sequence<I...>) {
    return ((law == I ? (f(std::tuple_element_t<I, List>{}), true) : false) || ...);
  }
  (std::make_index_sequence<std::tuple_size_v<List>>{});
  if (!found) std::abort();
}

}  // namespace agglo
