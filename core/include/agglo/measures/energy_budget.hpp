#pragma once
// The energy budget of a run (docs/model.md#energy-budget): the energies a scene holds (kinetic,
// elastic in the springs, capillary in the bonds), and the work its dissipative forces do, added
// up step by step by an observer that reads the simulation after every step and never changes it.
//
// The work of each force over a step is the trapezoid of the last step's force and this one's on
// the step's motion (v dt at the half-step velocities the forces saw, v - dt/2 F/m after the
// step): the work velocity Verlet's kicks hand to the particles, so that
//   E_kinetic + E_elastic + D_normal + D_tangential + D_sliding + D_viscous + W_capillary
// stays at its value at the start to the order of dt^2 (a check on the integration, the laws and
// this record: the springs' energy is a state, worked out from the laws, not a sum of work):
//  - D_normal: the normal dashpots' force -gamma_n v_n, pairs and walls;
//  - the tangential force (spring, dashpot and Coulomb's limit together): its work less what the
//    spring took up in the step (k_t |xi|^2 / 2 after less before) is dissipated, by the dashpot
//    (D_tangential) in a step where the contact sticks, by sliding (D_sliding) where it slides
//    (the kernel's flag; at a wall, a tangential force at Coulomb's limit);
//  - D_viscous: the bridges' lubrication, eta's force times v_n dt;
//  - W_capillary: the work done against the capillary forces, on each pair's gap,
//    -(f_c before + f_c after) / 2 (h after - h before). The force of a step is the one the
//    integrator applied, so a bond that forms, breaks or takes other liquid is counted as the
//    particles felt it. It splits into the change of the bonds' capillary potential (a state:
//    capillary_potential()) and what the bridges dissipated.
// Springs store k_n delta^2 / 2 (or Hertz's 2/5 f delta) and k_t |xi|^2 / 2 (Mindlin's stiffness
// at the present overlap: exact for the paper's constant k_t).
#include <cstdint>
#include <vector>

#include "agglo/base/aligned.hpp"

namespace agglo {

class Simulation;
namespace io {
class BinaryWriter;
class BinaryReader;
}  // namespace io

// What a scene holds at one instant (J).
struct StoredEnergy {
  double kinetic = 0;             // translation and rotation
  double elastic_normal = 0;      // normal springs, pairs and walls
  double elastic_tangential = 0;  // tangential springs, pairs and walls
  double capillary = 0;           // the bonds' potential (<= 0; 0 for a bond at rupture)
  double elastic() const { return elastic_normal + elastic_tangential; }
};
StoredEnergy stored_energy(const Simulation& sim);

// The capillary potential of the bonds present (J, <= 0): for each bond, minus the work its force
// does from the present gap to the rupture distance, -integral_h^{h_max} |f_c(s)| ds, with the
// contact force held for h < 0. Gauss-Legendre on the bridge law's own force (bridge_force()).
double capillary_potential(const Simulation& sim);

// Work done since start() (J, each >= 0 but for the capillary work).
struct DissipatedEnergy {
  double normal = 0;      // normal dashpots
  double tangential = 0;  // tangential dashpots (the contacts' steps that stick)
  double sliding = 0;     // Coulomb sliding (the steps that slide)
  double viscous = 0;     // the bridges' lubrication
  double capillary = 0;   // work done against the capillary forces
  double total() const { return normal + tangential + sliding + viscous + capillary; }
};

class EnergyBudget {
 public:
  // Takes the scene's state as the start (the last force phase's forces, gaps and springs).
  void start(const Simulation& sim);
  // Adds the work of the step just taken; call after every step.
  void after_step(const Simulation& sim);
  const DissipatedEnergy& dissipated() const { return dissipated_; }
  bool started() const { return started_; }

  // The accumulated terms and the last step's forces, for checkpoints: a resumed run goes on to
  // the same bits (a loaded scene's forces are primed again, with other dashpot forces).
  void save(io::BinaryWriter& out) const;
  void load(io::BinaryReader& in);

 private:
  void remember(const Simulation& sim);

  bool started_ = false;
  DissipatedEnergy dissipated_;
  // The previous step's forces, by pair (keys ascending): gap, capillary force, normal dashpot,
  // tangential force and spring; and for each wall, by particle, the same three.
  std::vector<std::uint64_t> keys_;
  std::vector<double> gap_, capillary_, damping_, tangential_x_, tangential_y_, tangential_z_;
  std::vector<double> spring_x_, spring_y_, spring_z_;
  std::vector<std::vector<double>> wall_;
};

}  // namespace agglo
