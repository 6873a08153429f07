#include "agglo/contact_params.hpp"

namespace agglo {

ContactParams ContactParams::from(const Config& c) {
  ContactParams p;
  p.k_n = c.contact.k_n;
  p.k_t = c.contact.k_t;
  p.gamma_n = c.contact.gamma_n;
  p.gamma_t = c.contact.gamma_t;
  p.friction = c.contact.friction;
  p.damping = c.contact.damping;
  p.damping_ratio = c.contact.damping_ratio;
  p.kappa = c.capillary.kappa_value();
  p.contact_angle = c.capillary.contact_angle;
  p.lambda_prefactor = c.capillary.lambda_prefactor;
  return p;
}

}  // namespace agglo
