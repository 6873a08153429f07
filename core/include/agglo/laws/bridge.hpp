#pragma once
// What a capillary bridge law is to the engine (docs/model.md#capillary-bridges). A law is a
// struct with
//   name                          its value of the key capillary.law;
//   constants(params, r_i, r_j)   the pair's BridgeConstants, worked out once a pair-list build;
//   bond_scale(V_b, a, b)         the part of the decay that depends on the bond alone (a and b
//                                 are the constants' shape_a and shape_b): the kernel keeps it
//                                 per bond while V_b stays; vectorisable (no call, no branch);
//   decay_argument(h, scale)      for a stretched bridge (0 <= h <= h_max), a number the law
//                                 turns into the force by decay(); vectorisable;
//   decay(x)                      f_c(h) / f_c(contact), in (0, 1];
//   fast_decay(x), in_fast_range(x)  optional, for a decay() that does not vectorise whole
//                                 (an exponential): a vectorisable form equal to decay(x) where
//                                 in_fast_range(x); the kernel runs it on every pair and calls
//                                 decay() only for the bridges that hold outside that range;
//   force_per_radius(params)      |f_c| in contact over the pair's radius for equal spheres (N/m):
//                                 the scale of the capillary forces (the relaxation's criterion).
// The force in contact (h < 0) is the constants' contact_force; beyond the rupture distance it is
// 0. Every law ruptures at eq. 3's h_max = (1 + theta/2) V_b^(1/3) (contact_law.hpp): the liquid
// rules (docs/model.md#liquid) rest on it, and Willett's law takes it from Lian et al. (1993),
// where eq. 3 comes from.
//
// The pair kernel (forces.cpp) and the scalar bridge_force() below evaluate a law with the same
// expressions, so they give the same bits; laws are listed in bridge_laws.hpp.
#include "agglo/laws/contact_law.hpp"

namespace agglo {

struct BridgeConstants {
  double contact_force;  // f_c in contact, h < 0 (N, <= 0)
  double shape_a;        // the law's first constant of the pair
  double shape_b;        // its second
};

// f_c of a bond of volume V_b at gap h under `Law` (N, <= 0): the scalar form of the kernel's.
template <class Law>
double bridge_force(const BridgeConstants& b, double h, double bond_volume, double contact_angle) {
  if (h < 0.0) return b.contact_force;
  if (!within_rupture_distance(h, bond_volume, contact_angle)) return 0.0;
  const double scale = Law::bond_scale(bond_volume, b.shape_a, b.shape_b);
  return b.contact_force * Law::decay(Law::decay_argument(h, scale));
}

}  // namespace agglo
