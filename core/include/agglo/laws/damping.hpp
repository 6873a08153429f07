#pragma once
// What a damping law is to the engine (contact.damping; docs/model.md#time-step-and-stability): it
// sets the normal and the tangential dashpot of a contact, gamma_n and gamma_t of eq. 1 and 5, once
// a pair-list build for every pair (pair_coefficients.cpp), and each step for the wall candidates
// (once for each run of candidates of the same R and m).
//
// A damping law is a struct with
//   name                       its value of the key;
//   caps                       whether it can give a dashpot below Table 1's gamma: the stability
//                              record lists the pair classes where it does (stability.cpp);
//   parameters                 (optional) the LawParameters it reads (law_parameter.hpp);
//   dashpots(params, k, m*)    the normal and tangential dashpots (N s/m) of a contact of
//                              effective mass m* whose laws' stiffnesses are k (laws/contact.hpp's
//                              reference_stiffness: k_n and k_t under the paper's springs).
// The laws are listed in damping_laws.hpp.
#include <cmath>

#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/law_parameter.hpp"

namespace agglo {

struct Stiffnesses {
  double normal, tangential;  // (N/m)
};

struct Dashpots {
  double normal, tangential;  // (N s/m)
};

// zeta: the ratio to critical damping of the "ratio" law, the cap of the capped ones.
inline constexpr LawParameter kDampingRatio{
    .section = "contact",
    .key = "damping_ratio",
    .default_value = 1.0,
    .lo = 0.0,
    .lo_open = true,
    .allowed = "> 0",
    .doc = "zeta of damping = \"ratio\", or the cap zeta_cap of the capped modes",
    .recorded_at_default = true};

// 2 zeta sqrt(k m*): zeta times the critical damping of a mass m* on a spring k (N s/m).
inline double damping_of_ratio(double zeta, double stiffness, double effective_mass) {
  return 2.0 * zeta * std::sqrt(stiffness * effective_mass);
}

}  // namespace agglo
