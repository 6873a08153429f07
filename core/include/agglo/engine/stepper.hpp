#pragma once
// Simulation: the scene (particles, walls, pair list and pair state) and the one place that orders
// the phases of a step. Velocity Verlet in its kick-drift-kick form, for translation and rotation:
//   v += dt/2 F/m, w += dt/2 T/I;  x += dt v;  walls move;  pair list if needed;  F, T;
//   v += dt/2 F/m, w += dt/2 T/I.
// Forces see the half-step velocities, as in LAMMPS's granular styles.
//
// Particles keep their index for the whole run (order them once, e.g. by cell_order(), before the
// Simulation is built): pair keys and the contact state they carry rely on it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agglo/base/errors.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/contacts.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/walls.hpp"
#include "agglo/liquid/liquid.hpp"

namespace agglo {

struct KickMasses;  // stepper.cpp

namespace io {
class BinaryWriter;
class BinaryReader;
}  // namespace io

// Thrown by a step when a particle moved farther than the skin in one step or became non-finite.
class DivergenceError : public RunError {
 public:
  DivergenceError(const std::string& message, std::size_t particle)
      : RunError(message), particle_(particle) {}
  std::size_t particle() const { return particle_; }

 private:
  std::size_t particle_;
};

class Simulation {
 public:
  // `skin` (m) is the Verlet skin of the pair list; a tenth of the smallest diameter is a good
  // default (see default_skin()).
  Simulation(ParticleStore particles, ContactParams params, double dt, double skin);

  // Adds a wall; returns its index. Walls may be added before the first step only.
  std::size_t add_wall(PlanarWall wall);

  // The longest interaction beyond contact (m): the pair list covers it, so no pair that can
  // interact (a liquid bond at a distance) is ever missing from the list. Rebuilds the list and
  // refreshes the per-pair forces; the particles' forces and the contact state are untouched.
  void set_interaction_range(double range);

  // Multiplies particle i's mass and moment of inertia in the kicks by scale[i] (>= 1, one per
  // particle; compress.mass_scaling, stability.hpp's damping_mass_scales()). Forces, the pair
  // dashpots' m* and every measure keep the real masses. An empty vector: real masses (the
  // default). Before the first step only.
  void set_mass_scale(std::vector<double> scale);
  const std::vector<double>& mass_scale() const { return mass_scale_; }

  // A uniform body acceleration (m/s^2); none by default (docs/model.md#contact-forces: 1e-5 of the
  // capillary force).
  void set_gravity(Vec3 gravity);
  Vec3 gravity() const { return gravity_; }

  // Puts the liquid on: distributes V_L over the pairs (docs/model.md#liquid) and from then on
  // updates the bonds after every force phase. Activation is explicit: the compression app calls it
  // once the granule is in place.
  void activate_liquid(const LiquidParams& params);
  LiquidBonds* liquid() { return liquid_.get(); }
  // The liquid update of a step (the stepper runs it after each force phase), with the widenings
  // of the pair list it asks for. Requires active liquid.
  void update_liquid();
  const LiquidBonds* liquid() const { return liquid_.get(); }

  void step();
  void run(std::uint64_t steps);

  // Evaluates the particles' and walls' forces at the current state, leaving the contact state
  // (tangential springs) exactly as it is: for a new scene, or after a wall was moved by hand.
  void prime_forces();
  // Re-evaluates only the per-pair forces and gaps that observers read (after a rebuild in the
  // middle of a step), leaving the particles' forces and the contact state alone.
  void refresh_pair_forces();

  const ParticleStore& particles() const { return particles_; }
  ParticleStore& particles() { return particles_; }
  const std::vector<PlanarWall>& walls() const { return walls_; }
  std::vector<PlanarWall>& walls() { return walls_; }
  const std::vector<WallContacts>& wall_contacts() const { return wall_contacts_; }
  const PairList& pairs() const { return pairs_; }
  const PairState& pair_state() const { return state_; }
  PairState& pair_state() { return state_; }
  const PairForces& pair_forces() const { return pair_forces_; }
  // The per-pair constants of the laws for the current list (dashpots, bridge constants).
  const PairCoefficients& pair_coefficients() const { return pair_coefficients_; }
  const ContactParams& params() const { return params_; }

  double dt() const { return dt_; }
  double time() const { return time_; }
  std::uint64_t steps_done() const { return steps_; }
  // Bonds dropped by a rebuild: stays 0 while the interaction range covers every bond.
  std::uint64_t lost_bonds() const { return lost_bonds_; }

  static double default_skin(const ParticleStore& particles);

  // The complete state (particles, walls and their contacts, pair state, liquid, clock) for a
  // checkpoint; a loaded Simulation continues bitwise as the saved one would have.
  void save(io::BinaryWriter& out) const;
  static std::unique_ptr<Simulation> load(io::BinaryReader& in);

 private:
  // The second half kick of the calling thread's share of the particles (forces.hpp): every
  // thread of the calling team runs it (the force phase's team when dry; a team of its own after
  // the liquid update when wet).
  void half_kick();
  // The first half kick and the drift; true when the pair list must be rebuilt.
  bool kick_and_drift();
  // The kicks' 1/m and 1/I: the particles' own, or the scaled ones of set_mass_scale().
  KickMasses kick_masses() const;
  [[noreturn]] void report_divergence() const;
  void rebuild_pairs();
  // Runs a liquid update (activation or a step's) and grants the pair-list ranges it asks for,
  // calling it again while it asks to decide again.
  void run_liquid(RangeRequest (LiquidBonds::*update)(Simulation&));
  // The particles' and walls' forces with the given springs and wall contact state, then (if
  // then_kick) the second half kick.
  void evaluate_forces(PairState& state, std::vector<WallContacts>& wall_state, double spring_dt,
                       bool then_kick);
  // The per-pair forces (contact and capillary) with the given springs.
  void evaluate_pair_forces(PairState& state, double spring_dt);

  ParticleStore particles_;
  ContactParams params_;
  double dt_, skin_, range_ = 0.0;
  Vec3 gravity_;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t lost_bonds_ = 0;
  std::vector<PlanarWall> walls_;
  std::vector<WallContacts> wall_contacts_;
  PairList pairs_;
  PairState state_;
  PairCoefficients pair_coefficients_;
  PairForces pair_forces_;
  std::vector<WallCandidates> wall_candidates_;
  std::unique_ptr<LiquidBonds> liquid_;
  // The kicks' 1/m and 1/I where masses are scaled (empty: the particles' own).
  std::vector<double> mass_scale_;
  AlignedVector<double> kick_inv_mass_, kick_inv_inertia_;
  friend struct SimulationCodec;
};

// V_L = ratio x the particles' solid volume (m^3).
double liquid_volume(const ParticleStore& particles, double volume_ratio);

}  // namespace agglo
