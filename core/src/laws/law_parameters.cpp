// The registry of the laws' parameters: every parameter that a law of the lists declares, once.
#include <algorithm>
#include <tuple>
#include <utility>

#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"
#include "agglo/laws/law_parameter.hpp"

namespace agglo {

namespace {

template <class Law>
void add_parameters(std::vector<const LawParameter*>& out) {
  if constexpr (requires { Law::parameters; })
    for (const LawParameter* p : Law::parameters)
      if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);  // shared: once
}

template <class List>
void add_list(std::vector<const LawParameter*>& out) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (add_parameters<std::tuple_element_t<I, List>>(out), ...);
  }
  (std::make_index_sequence<std::tuple_size_v<List>>{});
}

}  // namespace

const std::vector<const LawParameter*>& law_parameters() {
  static const std::vector<const LawParameter*> all = [] {
    std::vector<const LawParameter*> out;
    add_list<DampingLaws>(out);
    add_list<NormalLaws>(out);
    add_list<TangentialLaws>(out);
    add_list<BridgeLaws>(out);
    add_parameters<BridgeViscosity>(out);
    return out;
  }();
  return all;
}

const LawParameter* find_law_parameter(std::string_view name) {
  for (const LawParameter* p : law_parameters())
    if (p->name() == name) return p;
  return nullptr;
}

LawParameterValues::LawParameterValues() {
  const std::vector<const LawParameter*>& all = law_parameters();
  if (all.size() > kCapacity) std::abort();  // raise kCapacity (law_parameter.hpp)
  for (const LawParameter* p : all) {
    parameters_[count_] = p;
    values_[count_++] = p->default_value;
  }
}

}  // namespace agglo
