#pragma once
// The normal and tangential contact laws a run can choose (contact.normal, contact.tangential).
// Adding one: a file beside these (contact.hpp says what it defines) and its name in a list below.
#include <cstddef>
#include <tuple>

#include "agglo/laws/law_list.hpp"
#include "agglo/laws/normal_hertz.hpp"
#include "agglo/laws/normal_linear.hpp"
#include "agglo/laws/tangential_linear.hpp"
#include "agglo/laws/tangential_mindlin.hpp"

namespace agglo {

using NormalLaws = std::tuple<LinearNormal, HertzNormal>;
using TangentialLaws = std::tuple<LinearTangential, MindlinTangential>;

// Calls f(Normal{}, Tangential{}) with the laws of the indices (law_list.hpp's with_law).
template <class F>
void with_contact_laws(std::size_t normal, std::size_t tangential, F&& f) {
  with_law<NormalLaws>(normal, [&]<class Normal>(Normal) {
    with_law<TangentialLaws>(tangential,
                             [&]<class Tangential>(Tangential) { f(Normal{}, Tangential{}); });
  });
}

}  // namespace agglo
