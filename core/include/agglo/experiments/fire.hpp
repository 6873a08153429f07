#pragma once
// FIRE relaxation (Bitzek, Koskinen, Gähler, Moseler & Gumbsch, Phys. Rev. Lett. 97, 170201,
// 2006) as a velocity filter between steps, for bringing a packing to rest. Plain damped dynamics
// relaxes a frictionless packing near jamming slowly: the dashpots act on normal relative motion
// only, and the soft modes of a nearly isostatic packing are mostly sliding. FIRE steers the
// velocities towards the forces while the system runs downhill (power F.v > 0) and stops it dead
// when it starts uphill, which relaxes those modes far faster. Only the packing protocol uses it;
// it changes velocities, never forces, so a state it leaves at rest is a true static equilibrium.
//
// The time step stays fixed (the Simulation owns it), so of FIRE's rules only the mixing
// v <- (1 - a) v + a |v| F/|F| (and the same for spins with torques), the reset v = 0 when
// F.v + T.w <= 0, and the decay of a after `min_downhill` downhill steps remain.
#include <cstdint>

#include "agglo/engine/particles.hpp"

namespace agglo {

struct FireParams {
  double mixing_start = 0.1;   // a after a reset (FIRE: 0.1)
  double mixing_decay = 0.99;  // a *= this on each downhill step after min_downhill (FIRE: 0.99)
  int min_downhill = 5;        // (FIRE: 5)
};

class Fire {
 public:
  explicit Fire(const FireParams& params = {});
  // Filters the velocities against the forces of the last force evaluation. Call between steps.
  void apply(ParticleStore& particles);
  std::uint64_t resets() const { return resets_; }

 private:
  FireParams params_;
  double mixing_;
  int downhill_ = 0;
  std::uint64_t resets_ = 0;
};

}  // namespace agglo
