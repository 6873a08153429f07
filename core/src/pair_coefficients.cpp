#include "agglo/pair_coefficients.hpp"

#include <algorithm>
#include <cmath>

#include "agglo/contact_law.hpp"

namespace agglo {

void PairCoefficients::update(const ParticleStore& p, const PairList& pairs,
                              const ContactParams& c) {
  const std::size_t np = pairs.size();
  if (list_build_ == pairs.builds() && gamma_n.size() == np) return;
  for (auto* v : {&gamma_n, &gamma_t, &bridge_force, &decay_prefactor, &harmonic_radius})
    v->resize(np);
  const int* __restrict first = pairs.first.data();
  const int* __restrict second = pairs.second.data();
#pragma omp parallel for schedule(static)
  for (std::size_t q = 0; q < np; ++q) {
    const int i = first[q], j = second[q];
    const double ri = p.radius[i], rj = p.radius[j];
    const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
    gamma_n[q] = pair_damping(c.damping, c.gamma_n, c.damping_ratio, c.k_n, m_eff);
    gamma_t[q] = tangential_damping(c.damping, c.gamma_t, c.damping_ratio, c.k_n, c.k_t, m_eff);
    const BridgeConstants b = bridge_constants(c.kappa, c.lambda_prefactor, ri, rj);
    bridge_force[q] = b.contact_force;
    decay_prefactor[q] = b.decay_prefactor;
    harmonic_radius[q] = b.harmonic_radius;
  }
  list_build_ = pairs.builds();
}

}  // namespace agglo
