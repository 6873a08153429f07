#pragma once
// What a normal and a tangential contact law are to the engine (eq. 1 and 5;
// docs/model.md#other-laws-beside-the-papers). Both act only in contact (h < 0, an overlap of
// depth -h); the Coulomb test and the spring's history are the engine's, shared by every law, and
// the dashpots are the damping law's (damping.hpp).
//
// A normal law (contact.normal) is a struct with
//   name                                its value of the key;
//   per_pair                            whether it has a constant per pair, worked out once a
//                                       pair-list build by constant(params, R*);
//   needs_root                          whether elastic() reads root = sqrt(-h);
//   elastic(k_n, constant, h, root)     f_e at gap h < 0 (N, >= 0); vectorisable (no call, no
//                                       branch);
//   stiffness(params, R*, depth)        d f_e / d depth at that overlap (N/m): the spring limit's
//   k; energy_at_force(params, R*, f, s)   s times the elastic energy of a contact that carries f
//   (J).
// A tangential law (contact.tangential) is a struct with
//   name, per_pair, constant(params, R*), needs_root   as above;
//   stiffness(k_t, constant, root)      the k_t of eq. 5 at that overlap (N/m); vectorisable.
// R* = R_i R_j / (R_i + R_j) between two particles, R at a wall (effective_radius()). The laws
// are listed in contact_laws.hpp; the pair kernel, the walls and the scalar contact_force() below
// evaluate them with the same expressions, so they give the same bits.
#include <cmath>

#include "agglo/engine/contact_params.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/damping.hpp"
#include "agglo/laws/damping_laws.hpp"

namespace agglo {

// R* of two spheres. Against a wall (a sphere of infinite radius) R* is the sphere's radius:
// callers pass r_i itself, not this of an infinite r_j (inf / inf).
inline double effective_radius(double r_i, double r_j) {
  return r_i * r_j / (r_i + r_j);
}

// The overlap, as a fraction of R*, at which a law whose stiffness grows with the overlap (Hertz,
// Mindlin) is taken to have its stiffness where one number is needed: the spring limit of the
// time step, and the 2 zeta sqrt(k m*) of the damping laws. The capillary forces of the paper's
// granules press contacts to about 10^-4 R*; 1 % covers the platens' at the peak with room to
// spare.
inline constexpr double kStabilityOverlap = 0.01;

// The laws' stiffness between bodies of effective radius R* at kStabilityOverlap R*: k_n and k_t
// themselves for the paper's springs.
template <class Normal, class Tangential>
Stiffnesses reference_stiffness(const ContactParams& c, double effective_radius) {
  const double depth = kStabilityOverlap * effective_radius;
  return {
      Normal::stiffness(c, effective_radius, depth),
      Tangential::stiffness(c.k_t, Tangential::constant(c, effective_radius), std::sqrt(depth))};
}

// A contact's dashpots under its damping law (contact.damping, damping_laws.hpp) with the laws'
// reference_stiffness(): the paper's springs give k_n and k_t, so their dashpots are those of
// docs/model.md#time-step-and-stability bit for bit. The damping law is chosen here, by its index
// (with_law): called per pair at list builds and per wall candidate whose R and m differ from the
// candidate's before it, never in the pair loop.
template <class Normal, class Tangential>
Dashpots contact_dashpots(const ContactParams& c, double effective_radius, double effective_mass) {
  const Stiffnesses k = reference_stiffness<Normal, Tangential>(c, effective_radius);
  Dashpots d{};
  with_law<DampingLaws>(
      c.damping_law, [&]<class Damping>(Damping) { d = Damping::dashpots(c, k, effective_mass); });
  return d;
}

struct ContactForceOfLaws {
  double elastic;    // f_e (N)
  double stiffness;  // k_t (N/m)
};

// f_e and k_t of one contact at gap h < 0 under the laws (constants as the laws' constant()).
template <class Normal, class Tangential>
ContactForceOfLaws contact_force(const ContactParams& c, double normal_constant,
                                 double tangential_constant, double h) {
  const double root = Normal::needs_root || Tangential::needs_root ? std::sqrt(-h) : 0.0;
  return {Normal::elastic(c.k_n, normal_constant, h, root),
          Tangential::stiffness(c.k_t, tangential_constant, root)};
}

}  // namespace agglo
