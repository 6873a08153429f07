#pragma once
// Step 1 of the protocol (docs/model.md#packing): a dense packing of spheres in a box. Diameters
// drawn uniform in volume fraction, placed without overlap by random sequential addition, then
// compacted isotropically by six frictionless walls under the pressure servo of box_servo.hpp until
// at rest; and the measures of its core (away from the walls).
#include <cstdint>
#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "agglo/base/random.hpp"
#include "agglo/engine/forces.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/box.hpp"
#include "agglo/experiments/box_servo.hpp"
#include "agglo/setup/config.hpp"

namespace agglo {

// n diameters (m) by the sampler of docs/model.md#packing (diameter_from_uniform), in draw order.
std::vector<double> sample_diameters(std::size_t n, double d_min, double d_max, Random& rng);

struct Placement {
  ParticleStore particles;  // ids 1..n in draw order, at rest
  Box box;                  // the cube they fill (m)
};

// Random sequential addition: the spheres, largest first (small ones fill the gaps the large
// ones leave), each at a uniformly random position in a cube sized for `packing_fraction`,
// redrawn until it overlaps none placed before and lies inside the cube. Throws InputError
// naming pack.packing_fraction_start when a sphere finds no place in `max_tries` draws (random
// sequential addition saturates near 0.38 for equal spheres).
Placement random_placement(const std::vector<double>& diameters, double packing_fraction,
                           double density, Random& rng, int max_tries = 100000);

// Whether two spheres of the set overlap (h < 0); for checks and tests (cell grid, O(n)).
bool any_overlap(const ParticleStore& particles);

// The core of a packing: the region farther than `margin` (m) from every wall.
struct CoreMeasures {
  Box region;                   // the walls' box shrunk by margin on every side
  std::size_t particles = 0;    // centres inside the region
  std::size_t rattlers = 0;     // of those, with fewer than 2 contacts
  double packing_fraction = 0;  // solid inside the region / its volume
  double coordination = 0;      // contacts per non-rattler core particle (h < 0, any partner)
  nlohmann::json to_json() const;
};

// Core measures. The packing fraction counts the solid inside the region exactly, spheres cut by
// its faces by the part inside (sphere_box_volume): counting whole the spheres centred inside is
// biased by the layering the walls impose, by +0.05 on a 2000-sphere box with a margin of 2 d_max.
// The coordination is over the particles centred in the region, contacts being the pairs with
// h < 0; rattlers (fewer than 2 contacts, docs/model.md#packing) are left out of it. A box not
// wider than twice the margin has no core: both measures are then NaN.
CoreMeasures core_measures(const ParticleStore& particles, const PairList& pairs,
                           const PairForces& forces, const Box& walls, double margin);

// Whether a compaction is at rest: every criterion below its threshold, at `checks` successive
// checks (a moment of rest, e.g. just after FIRE stopped the particles, does not count).
struct RestCriteria {
  // Kinetic energy (translation + rotation) over the elastic energy stored in the contacts,
  // k_n h^2 / 2 summed over pairs and wall contacts: the motion left is a small fraction of what
  // the contacts hold, whatever the pressure. At 1e-2 a grain moves by about 0.5 % of its contact
  // overlap in a contact time; 1e-3 is out of reach in reasonable time at size ratio 5, where the
  // slow creep of a packing this close to jamming keeps it near 1e-2 for 1e5 steps and more.
  double kinetic_ratio = 1e-2;
  // Mean |net force| over the particles that are not rattlers / mean |normal force| over the
  // contacts: each grain's forces balance to about 1 % of a contact force. Rattlers are left
  // out: a grain with fewer contacts (walls included) than it needs to be held in place — 4
  // frictionless (d + 1 in 3D, the usual rattler of jamming studies), 2 with friction — carries
  // its few forces unbalanced whatever the packing does, and at size ratio 5 the small ones that
  // rattle in the cages of the large held the ratio at 0.2-0.4 for millions of steps. They carry
  // no stress.
  double unbalanced_ratio = 1e-2;
  // |mean wall stress - target| / target.
  double pressure_tolerance = 0.02;
  int checks = 3;
  nlohmann::json to_json() const;
};

struct RestMeasures {
  double kinetic_energy = 0;    // (J)
  double elastic_energy = 0;    // (J)
  double kinetic_ratio = 0;     // kinetic / elastic (inf without contacts)
  double unbalanced_ratio = 0;  // mean |F_i| over non-rattlers / mean contact force (inf
                                // without contacts)
  std::size_t rattlers = 0;     // particles left out of unbalanced_ratio (see RestCriteria)
  double pressure_error = 0;    // |mean wall stress - P| / P
  std::size_t contacts = 0;     // pairs with h < 0
  bool at_rest(const RestCriteria& c) const;
  nlohmann::json to_json() const;
};

RestMeasures rest_measures(const Simulation& sim, const BoxServo& servo);

// The knobs of the compaction, with the defaults agglo-pack uses (see box_servo.hpp for the
// phases). Rates are given as inertial numbers I = e <d> sqrt(rho / P), <d> the number-mean
// diameter and P the target pressure; E* = k_n / <d>.
struct PackTuning {
  RestCriteria rest;
  // The servo's K in units of E*: the stress per unit strain measured on the way to the overshoot
  // was 0.43, 0.48 and 0.40 E* at size ratios 1, 2 and 5 (2000 particles).
  double modulus_fraction = 0.5;
  double fast_inertial_number = 0.1;       // the loose phase
  double approach_inertial_number = 2e-2;  // about 2e-3 at the overshoot stress
  double fast_until_fraction = 0.55;
  // The approach ends at max(2 P, overshoot_strain x E*): overlaps of about 1 % of a diameter.
  double overshoot_strain = 1e-2;
  // tau in units of the time a wave at c = sqrt(E*/rho) takes to cross the box's edge at a
  // packing fraction of 0.64: the proportional servo's loop time.
  double response_waves = 2.0;
  double hold_responses = 1.0;      // the servo's hold_time in units of tau
  double false_jam_fraction = 0.5;  // see box_servo.hpp
  double integral_responses = 5.0;  // see box_servo.hpp
  // The hold at the overshoot ends when the unbalanced force ratio is below this.
  double hold_unbalanced_ratio = 0.02;
  // FIRE (fire.hpp) on the particles while regulating: without it the residual sliding motion
  // of a frictionless packing near jamming keeps the kinetic energy at a few 1e-3 of the elastic
  // energy for 1e5 steps and more.
  bool fire = true;
  // Background drag while regulating: v and w lose dt / t_drag of themselves every step, t_drag
  // this many contact times sqrt(m/k_n) of a sphere of the mean diameter; 0 = none, the
  // default: FIRE alone brings the packing to rest as fast or faster (2000 spheres, seed 1:
  // 49 600 against 48 800 steps at size ratio 1, 67 800 against 94 300 at 2, 491 000 against
  // 935 000 at 5, drag 0 against 20, measured with the mass scaling then under test,
  // docs/packing.md; with real masses and no drag, 136 000 to 151 000 steps at size ratio 5).
  double drag_contact_times = 0.0;
  int check_every = 100;  // steps between rest checks and progress reports
  std::uint64_t max_steps = 20'000'000;
  // Margin of the core region, in units of the largest diameter (docs/model.md#packing: 2).
  double core_margin_diameters = 2.0;
};

struct PackProgress {
  std::uint64_t steps = 0;
  ServoPhase phase = ServoPhase::fast;
  double box_packing_fraction = 0;
  double pressure = 0;     // mean wall stress (Pa)
  double strain_rate = 0;  // of the box, compression positive (1/s)
  RestMeasures rest;
  double fraction_done = 0;                // a rough 0..1 estimate, for a progress bar
  const Simulation* simulation = nullptr;  // the state, for observers that read more (read only)
};

struct PackResult {
  ParticleStore particles;  // at rest, velocities zeroed
  Box box;                  // the walls at the end (m)
  Vec3 stress;              // per-axis wall stress (Pa)
  double pressure = 0;      // their mean (Pa)
  double box_packing_fraction = 0;
  CoreMeasures core;
  // The same measures one d_max from the walls: a box of a few thousand spheres at size ratio 5
  // is under 5 d_max wide, so its 2 d_max core holds only a handful of them.
  CoreMeasures core_one_diameter;
  RestMeasures rest;
  StabilityLimits limits;
  BoxServoParams servo;
  PackTuning tuning;
  std::uint64_t steps = 0;
  std::uint64_t pair_list_builds = 0;
  std::uint64_t steps_to_regulate = 0;  // steps until the last start of the regulate phase
  int false_jams = 0;                   // see box_servo.hpp
  double peak_pressure = 0;             // highest mean wall stress met (Pa)
  double placement_seconds = 0, compaction_seconds = 0;
};

using PackObserver = std::function<void(const PackProgress&)>;

// The whole of step 1 from a configuration: pack.particles diameters from particles.d_max and
// size_ratio with run.seed; random placement at pack.packing_fraction_start; compaction with
// particle friction pack.friction, cohesion off, the contact law of [contact] and the time step of
// choose_time_step (run.dt, "auto"); until at rest by tuning.rest. Throws InputError for an
// unusable configuration, RunError if the run diverges or is not at rest within max_steps.
PackResult make_packing(const Config& config, const PackTuning& tuning = {},
                        const PackObserver& observer = {});

}  // namespace agglo
