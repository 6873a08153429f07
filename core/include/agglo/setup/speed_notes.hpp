#pragma once
// Settings under which a run takes many times the steps of a documented alternative: a line for
// each, naming the key, the step it leads to and the alternative's, printed when the run starts.
// Notes, not refusals: the setting may be what the user wants.
#include <string>
#include <vector>

#include "agglo/setup/config.hpp"

namespace agglo {

// A step this many times below the alternative's is worth a note.
inline constexpr double kSlowStepRatio = 2.0;

// `tangential`: whether contacts carry a tangential force (false for a frictionless packing);
// `scale_masses`: compress.mass_scaling = "damping" applies (the damping limit then binds no
// step).
std::vector<std::string> slow_setting_notes(const Config& config, bool tangential,
                                            bool scale_masses);

}  // namespace agglo
