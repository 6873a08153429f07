#include "agglo/contact_params.hpp"

#include "agglo/errors.hpp"
#include "agglo/laws/bridge_laws.hpp"

namespace agglo {

ContactParams::ContactParams(const Config& c)
    : k_n(c.contact.k_n),
      k_t(c.contact.k_t),
      gamma_n(c.contact.gamma_n),
      gamma_t(c.contact.gamma_t),
      friction(c.contact.friction),
      damping(c.contact.damping),
      damping_ratio(c.contact.damping_ratio),
      bridge_law(bridge_law_index(c.capillary.law)),
      kappa(c.capillary.kappa_value()),
      surface_tension(c.capillary.surface_tension),
      contact_angle(c.capillary.contact_angle),
      lambda_prefactor(c.capillary.lambda_prefactor),
      viscosity(c.capillary.viscosity) {
  // load_config refuses an unknown law; a Config built in code may still hold one.
  if (bridge_law == kBridgeLawCount)
    throw InputError("capillary.law: no bridge law \"" + c.capillary.law + "\"");
}

}  // namespace agglo
