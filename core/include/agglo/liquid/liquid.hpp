#pragma once
// Liquid bonds (docs/model.md#liquid): which pairs hold a capillary bridge and how much liquid each
// holds, in the two modes "uniform" and "local", with the exact volume audit
//   sum of bond volumes + sum of free liquid on particles = V_L.
//
// The bond volumes live in the pair state (PairState::bond_volume), so they travel with the pairs
// across rebuilds; the free liquid lives here, one value a particle. The update runs after the
// force phase of a step, on the gaps that phase has just computed, and decides the bonds the next
// force evaluation sees (a lag of one step, O(dt), that saves a second pass over the pairs).
//
// The pair list always covers the longest rupture distance a bond can have: each update compares
// the largest h_max in use with the list's range and, where the list falls short, asks the stepper
// for a wider one (RangeRequest) before any bond could be missed. The liquid never rebuilds the
// list itself: it reads the scene and writes the bond volumes, and the stepper owns the list.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "agglo/base/aligned.hpp"
#include "agglo/engine/contacts.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

class Simulation;
struct SimulationCodec;

struct LiquidParams {
  LiquidMode mode = LiquidMode::uniform;
  double total_volume = 0;   // V_L (m^3)
  int update_every = 1;      // steps between updates
  double contact_angle = 0;  // theta (rad), for h_max
};

struct LiquidCounters {
  std::size_t bonds = 0;        // pairs holding liquid
  std::size_t contacts = 0;     // pairs with h < 0
  std::uint64_t formed = 0;     // bonds formed since activation
  std::uint64_t broken = 0;     // bonds broken since activation
  double wet_coordination = 0;  // 2 bonds / particles
  // over the particles with at least two bonds (rattlers out, docs/model.md#coordination-numbers)
  double wet_coordination_without_rattlers = 0;
  double contact_coordination = 0;  // 2 contacts / particles
};

// The uniform fixed point (docs/model.md#how-it-is-shared-out) on gaps sorted ascending: the
// largest N such that the N smallest gaps are all < h_max(V_L / N). Returns N (0 when no gap
// qualifies). Pairs at equal gaps are taken in pair-key order (the sort is by gap, then pair
// index), so a tie that the rule splits is split the same way on any thread count.
std::size_t uniform_bond_count(const std::vector<double>& sorted_gaps, double total_volume,
                               double contact_angle);

// A pair of select_uniform_bonds()'s window: its gap beside its index, so that the sort compares
// values it holds rather than loading each gap through the index.
struct WindowPair {
  double gap;
  int index;
};

// The bonds of the uniform rule: the first `count` pairs in (gap, pair index) order, of which
// `last` is the last (-1 when count is 0). The gaps near `centre` (within `width`, m; infinite:
// all of them) are sorted, the others only counted; the window widens until it holds the
// threshold, so the answer does not depend on centre and width. `window` is scratch space.
struct UniformBonds {
  std::size_t count = 0;
  int last = -1;
};
UniformBonds select_uniform_bonds(const AlignedVector<double>& gaps, double total_volume,
                                  double contact_angle, double centre, double width,
                                  std::vector<WindowPair>& window);

// V_L for liquid.amount = "debonding_distance" (docs/model.md#how-much-liquid): the volume that
// makes the uniform rule's rupture distance equal `distance` (m) on the current state, N_b
// (distance / (1 + theta/2))^3 with N_b the pairs whose gap is below `distance`. Widens the pair
// list to cover `distance` first (a rebuild, no step), so every such pair is counted.
double liquid_volume_for_rupture_distance(Simulation& sim, double distance, double contact_angle);

// The bonds' liquid against the pendular regime, in which each bridge is a separate ring around
// its contact: V_b / min(R_i, R_j)^3 against kPendularVolumeLimit, the volume of the toroidal
// bridge between two touching equal spheres at a half-filling angle of 30 degrees (theta = 0),
// where the bridges of neighbouring contacts of a dense packing begin to merge (funicular).
inline constexpr double kPendularVolumeLimit = 0.0595;
struct PendularCheck {
  std::size_t bonds = 0;
  double pendular_fraction = 1;  // of the bonds, V_b / R_min^3 <= kPendularVolumeLimit
  double largest = 0;            // largest V_b / R_min^3
};
PendularCheck pendular_check(const Simulation& sim);

// What a liquid update asks of the stepper: a pair list reaching `range` (m; 0: the list as it
// is), and, when `decide_again`, the same update called once more on the widened list before the
// step goes on (the bonds are then decided on a list that holds every pair they may take).
struct [[nodiscard]] RangeRequest {
  double range = 0;
  bool decide_again = false;
};

class LiquidBonds {
 public:
  explicit LiquidBonds(LiquidParams params);

  // Distributes V_L over the pairs by the uniform rule (both modes start so), no free liquid.
  // Called by the stepper until it asks for nothing more (Simulation::activate_liquid).
  RangeRequest activate(Simulation& sim);
  // Called by the stepper after each force phase, and again as long as it asks to decide again
  // (Simulation::update_liquid).
  RangeRequest after_forces(Simulation& sim);
  // Liquid of bonds a rebuild could not carry (never while the range covers every h_max): put on
  // the two particles as films, in the ratio of their radii, so none is lost.
  void keep_as_films(const ParticleStore& particles,
                     const std::vector<PairState::CarryReport::LostBond>& lost);

  // |sum of bonds + sum of free liquid - V_L| / V_L now; also folds it into max_audit_error().
  double audit(const Simulation& sim);
  double max_audit_error() const { return max_audit_error_; }
  // Sum of bond volumes + free liquid (m^3).
  double liquid_total(const Simulation& sim) const;

  LiquidCounters counters(const Simulation& sim) const;
  const AlignedVector<double>& free_liquid() const { return free_; }
  const LiquidParams& params() const { return params_; }
  // Longest rupture distance among the bonds (m).
  double longest_rupture_distance(const Simulation& sim) const;

 private:
  RangeRequest update_uniform(Simulation& sim);
  RangeRequest update_local(Simulation& sim);
  // The range the pair list must reach to cover h_max of volume `largest_bond` (m), or 0 when it
  // does already.
  double range_short_of(const Simulation& sim, double largest_bond) const;

  LiquidParams params_;
  AlignedVector<double> free_;  // free liquid held on each particle (m^3)
  // The uniform rule's search window: gaps within width of centre (m) are sorted (infinite:
  // all); set from the last update's threshold.
  double window_centre_ = 0, window_width_ = INFINITY;
  std::vector<WindowPair> window_;  // the window's pairs, reused to save an allocation a step
  std::uint64_t formed_ = 0, broken_ = 0;
  double max_audit_error_ = 0;
  std::uint64_t updates_ = 0;
  // Within one update that asked to decide again: it has widened the list (the uniform rule then
  // sets the range from its exact N), and it is not a new update. Both false between steps, so
  // checkpoints need neither.
  bool widened_ = false, continuing_ = false;
  friend struct SimulationCodec;
};

}  // namespace agglo
