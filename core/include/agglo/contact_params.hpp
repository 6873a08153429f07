#pragma once
// The parameters the force kernels read, gathered from a Config once per run.
#include "agglo/config.hpp"

namespace agglo {

struct ContactParams {
  double k_n = 1000.0, k_t = 800.0;       // (N/m)
  double gamma_n = 5e-5, gamma_t = 5e-5;  // (N s/m)
  double friction = 0.0;                  // particle-particle mu
  DampingMode damping = DampingMode::viscous;
  double damping_ratio = 1.0;     // zeta ("ratio") or zeta_cap ("capped")
  double kappa = 0.45;            // capillary prefactor (N/m)
  double contact_angle = 0.0;     // (rad)
  double lambda_prefactor = 0.9;  // c_lambda

  static ContactParams from(const Config& config);
};

}  // namespace agglo
