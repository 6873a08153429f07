#include "agglo/contact_params.hpp"

namespace agglo {

ContactParams::ContactParams(const Config& c)
    : k_n(c.contact.k_n),
      k_t(c.contact.k_t),
      gamma_n(c.contact.gamma_n),
      gamma_t(c.contact.gamma_t),
      friction(c.contact.friction),
      damping(c.contact.damping),
      damping_ratio(c.contact.damping_ratio),
      kappa(c.capillary.kappa_value()),
      contact_angle(c.capillary.contact_angle),
      lambda_prefactor(c.capillary.lambda_prefactor) {}

}  // namespace agglo
