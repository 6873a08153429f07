#pragma once
// The particles' elastic constants, which the Hertz and Mindlin laws share (each lists both in its
// `parameters`; a wall is of the particles' material).
#include "agglo/laws/law_parameter.hpp"

namespace agglo {

inline constexpr LawParameter kYoungsModulus{
    .section = "contact",
    .key = "youngs_modulus",
    .default_value = 7e10,  // glass
    .lo = 0.0,
    .lo_open = true,
    .allowed = "> 0",
    .unit = "Pa",
    .doc = "Young's modulus E of the particles (and walls) for Hertz and Mindlin"};

inline constexpr LawParameter kPoissonRatio{.section = "contact",
                                            .key = "poisson_ratio",
                                            .default_value = 0.25,  // glass
                                            .lo = 0.0,
                                            .hi = 0.5,
                                            .hi_open = true,
                                            .allowed = "in [0, 0.5)",
                                            .doc = "Poisson's ratio nu for Hertz and Mindlin"};

}  // namespace agglo
