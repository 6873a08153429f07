#include "agglo/engine/contact_params.hpp"

#include "agglo/base/errors.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {

ContactParams::ContactParams(const Config& c)
    : k_n(c.contact.k_n),
      k_t(c.contact.k_t),
      gamma_n(c.contact.gamma_n),
      gamma_t(c.contact.gamma_t),
      friction(c.contact.friction),
      damping_law(law_index<DampingLaws>(c.contact.damping)),
      normal_law(law_index<NormalLaws>(c.contact.normal)),
      tangential_law(law_index<TangentialLaws>(c.contact.tangential)),
      bridge_law(bridge_law_index(c.capillary.law)),
      kappa(c.capillary.kappa_value()),
      surface_tension(c.capillary.surface_tension),
      contact_angle(c.capillary.contact_angle),
      laws(c.law_parameters) {
  // load_config refuses an unknown law; a Config built in code may still hold one.
  if (bridge_law == kBridgeLawCount)
    throw InputError("capillary.law: no bridge law \"" + c.capillary.law + "\"");
  if (damping_law == std::tuple_size_v<DampingLaws>)
    throw InputError("contact.damping: no damping law \"" + c.contact.damping + "\"");
  if (normal_law == std::tuple_size_v<NormalLaws>)
    throw InputError("contact.normal: no normal law \"" + c.contact.normal + "\"");
  if (tangential_law == std::tuple_size_v<TangentialLaws>)
    throw InputError("contact.tangential: no tangential law \"" + c.contact.tangential + "\"");
}

}  // namespace agglo
