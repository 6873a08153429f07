#include "agglo/engine/pair_coefficients.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/contact_laws.hpp"

namespace agglo {

void PairCoefficients::update(const ParticleStore& p, const PairList& pairs,
                              const ContactParams& c) {
  const std::size_t np = pairs.size();
  if (list_build_ == pairs.builds() && gamma_n.size() == np) return;
  for (auto* v : {&gamma_n, &gamma_t, &bridge_force, &bridge_shape_a, &bridge_shape_b})
    v->resize(np);
  bond_scale.resize(np);
  bond_scale_volume.assign(np, std::numeric_limits<double>::quiet_NaN());
  const int* __restrict first = pairs.first.data();
  const int* __restrict second = pairs.second.data();
  with_bridge_law(c.bridge_law, [&]<class Law>(Law) {
#pragma omp parallel for schedule(static)
    for (std::size_t q = 0; q < np; ++q) {
      const int i = first[q], j = second[q];
      const BridgeConstants b = Law::constants(c, p.radius[i], p.radius[j]);
      bridge_force[q] = b.contact_force;
      bridge_shape_a[q] = b.shape_a;
      bridge_shape_b[q] = b.shape_b;
    }
  });
  with_contact_laws(c.normal_law, c.tangential_law,
                    [&]<class Normal, class Tangential>(Normal, Tangential) {
                      normal_constant.resize(Normal::per_pair ? np : 0);
                      tangential_constant.resize(Tangential::per_pair ? np : 0);
#pragma omp parallel for schedule(static)
                      for (std::size_t q = 0; q < np; ++q) {
                        const int i = first[q], j = second[q];
                        const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
                        const double r_eff = effective_radius(p.radius[i], p.radius[j]);
                        const Dashpots d = contact_dashpots<Normal, Tangential>(c, r_eff, m_eff);
                        gamma_n[q] = d.normal;
                        gamma_t[q] = d.tangential;
                        if constexpr (Normal::per_pair)
                          normal_constant[q] = Normal::constant(c, r_eff);
                        if constexpr (Tangential::per_pair)
                          tangential_constant[q] = Tangential::constant(c, r_eff);
                      }
                    });
  const double viscosity = c.laws[kBridgeViscosity];
  const bool viscous = viscosity > 0.0;
  lubrication.resize(viscous ? np : 0);
  lubrication_gap.resize(viscous ? np : 0);
  if (viscous) {
#pragma omp parallel for schedule(static)
    for (std::size_t q = 0; q < np; ++q) {
      const LubricationConstants l =
          lubrication_constants(viscosity, p.radius[first[q]], p.radius[second[q]]);
      lubrication[q] = l.coefficient;
      lubrication_gap[q] = l.gap_floor;
    }
  }
  list_build_ = pairs.builds();
}

}  // namespace agglo
