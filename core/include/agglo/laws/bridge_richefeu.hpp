#pragma once
// The paper's bridge (eq. 2-4; Richefeu, Radjai & El Youssoufi 2006):
//   f_c = -kappa R_g exp(-h / lambda),  R_g = sqrt(R_i R_j),
//   lambda = c_lambda r^(-1/2) sqrt(V_b / R_h),  r = max(R_i/R_j, R_j/R_i),
//   R_h = 2 R_i R_j / (R_i + R_j).
// Its parameter: c_lambda (capillary.lambda_prefactor). It also reads capillary.kappa, a typed key
// of config.hpp because its default follows gamma_s and theta and the relaxation's criterion
// reads it (force_per_radius).
#include <algorithm>
#include <cmath>
#include <string_view>

#include "agglo/base/exponential.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/bridge.hpp"
#include "agglo/laws/law_parameter.hpp"

namespace agglo {

inline constexpr LawParameter kLambdaPrefactor{
    .section = "capillary",
    .key = "lambda_prefactor",
    .default_value = 0.9,
    .lo = 0.0,
    .lo_open = true,
    .allowed = "> 0",
    .doc = "c_lambda of the paper's decay length (eq. 4, the paper's alpha)",
    .recorded_at_default = true};

struct RichefeuBridge {
  static constexpr std::string_view name = "richefeu";
  static constexpr const LawParameter* parameters[] = {&kLambdaPrefactor};

  // shape_a = c_lambda r^(-1/2), shape_b = R_h (m).
  static BridgeConstants constants(const ContactParams& c, double r_i, double r_j) {
    const double size_ratio = std::max(r_i / r_j, r_j / r_i);
    return {-c.kappa * std::sqrt(r_i * r_j), c.laws[kLambdaPrefactor] / std::sqrt(size_ratio),
            2.0 * r_i * r_j / (r_i + r_j)};
  }
  // lambda, and -h / lambda.
  static double bond_scale(double bond_volume, double decay_prefactor, double harmonic_radius) {
    return decay_length(decay_prefactor, harmonic_radius, bond_volume);
  }
  static double decay_argument(double h, double decay_length) { return -h / decay_length; }
  static double decay(double x) { return exponential(x); }
  // The kernel's vector form of decay(): the exponential's table path, for the x where it holds.
  static double fast_decay(double x) { return exponential_detail::main_path(x); }
  static bool in_fast_range(double x) { return exponential_detail::in_main_range(x); }
  static double force_per_radius(const ContactParams& c) { return c.kappa; }
};

}  // namespace agglo
