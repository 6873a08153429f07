#pragma once
// The parameters the force kernels read, gathered from a Config once per run.
#include <cstddef>

#include "agglo/setup/config.hpp"

namespace agglo {

struct ContactParams {
  // The configuration's defaults (config.hpp, and for the laws' own parameters their law's file:
  // each default is written once), so a ContactParams made in code and a run with an empty
  // configuration agree.
  ContactParams() : ContactParams(Config{}) {}
  explicit ContactParams(const Config& config);
  static ContactParams from(const Config& config) { return ContactParams(config); }

  double k_n, k_t;          // (N/m)
  double gamma_n, gamma_t;  // (N s/m)
  double friction;          // particle-particle mu
  std::size_t damping_law;  // contact.damping as its index in DampingLaws (laws/damping_laws.hpp)
  std::size_t normal_law;   // contact.normal as its index in NormalLaws (laws/contact_laws.hpp)
  std::size_t tangential_law;  // contact.tangential as its index in TangentialLaws
  std::size_t bridge_law;      // capillary.law as its index in BridgeLaws (laws/bridge_laws.hpp)
  double kappa;                // capillary prefactor (N/m)
  double surface_tension;      // gamma_s (N/m)
  double contact_angle;        // (rad)
  LawParameterValues laws;     // the laws' own parameters (laws/law_parameter.hpp)
};

}  // namespace agglo
