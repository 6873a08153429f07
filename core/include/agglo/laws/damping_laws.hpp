#pragma once
// The damping laws a run can choose (contact.damping). Adding one: a file beside these (damping.hpp
// says what it defines) and its name at the end of the list: checkpoints store a law's index.
#include <cstddef>
#include <tuple>

#include "agglo/laws/damping_capped.hpp"
#include "agglo/laws/damping_capped_per_mode.hpp"
#include "agglo/laws/damping_ratio.hpp"
#include "agglo/laws/damping_viscous.hpp"
#include "agglo/laws/law_list.hpp"

namespace agglo {

using DampingLaws = std::tuple<ViscousDamping, RatioDamping, CappedDamping, CappedPerModeDamping>;

}  // namespace agglo
