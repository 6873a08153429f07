#pragma once
// The per-pair constants of the contact laws: they depend only on the two particles' radii and
// masses, so they are worked out once per pair-list build instead of in every step. The damping
// coefficients would otherwise cost a square root and a branch per pair and step, the capillary
// constants two square roots and three divisions per bond and step.
#include <cstdint>

#include "agglo/base/aligned.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {

struct PairCoefficients {
  // The dashpots for the pair's m* (N s/m; docs/model.md#time-step-and-stability).
  AlignedVector<double> gamma_n, gamma_t;
  // The normal and tangential laws' constants (laws/contact.hpp), each empty when its law has
  // none (the paper's springs).
  AlignedVector<double> normal_constant, tangential_constant;
  // The bridge law's BridgeConstants (laws/bridge.hpp): the capillary force in contact (N) and
  // the law's two shape constants.
  AlignedVector<double> bridge_force, bridge_shape_a, bridge_shape_b;
  // The bridges' lubrication (laws/bridge_viscosity.hpp): 6 pi eta R*^2 (N s) and h_min (m); empty
  // when the viscosity is 0.
  AlignedVector<double> lubrication, lubrication_gap;
  // The kernel's cache of each bond's Law::bond_scale() and the V_b it was worked out for (NaN:
  // none yet): a square root and a division a bond and step otherwise, for a V_b that changes
  // only when the liquid rule hands out other volumes. Reset by every update that works the
  // constants out; written by the kernel, each pair by the thread that takes it.
  mutable AlignedVector<double> bond_scale, bond_scale_volume;

  // Works the constants out for every pair of `pairs`, unless they already belong to its
  // current build.
  void update(const ParticleStore& particles, const PairList& pairs, const ContactParams& params);

 private:
  std::uint64_t list_build_ = 0;  // PairList::builds() they were worked out for; 0: none
};

}  // namespace agglo
