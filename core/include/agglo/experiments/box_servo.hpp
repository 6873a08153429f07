#pragma once
// The pressure servo of an isotropic compaction (docs/model.md#packing): six frictionless walls,
// two per axis, closing on the particles until the mean normal stress on them equals the target
// pressure P.
//
// The box deforms by one isotropic strain rate e (compression positive): each wall moves towards
// the box centre at e L_a / 2, and the particles are carried along by the same homogeneous strain
// (x_a -> c_a + (x_a - c_a)(1 - e dt) every step). The affine part keeps the compaction uniform:
// without it the walls sweep the loose particles into dense layers along the walls while the
// middle stays loose. It moves positions only, not velocities, so the dashpots damp the particles'
// motion relative to the homogeneous strain; once the box is at rest it is zero. One rate for the
// three axes, driven by the mean stress: a servo per axis would shear the packing to even out the
// axes' stresses, and a frictionless packing near jamming has almost no shear stiffness, so it
// would flow without end instead of coming to rest. The axes' stresses are reported; their spread
// is the packing's own anisotropy.
//
// Why phases. The stress stays near zero until the packing jams and then rises by about E* =
// k_n/<d> per unit strain, so a target of typically 1e-4 E* is met within 1e-4 strain of jamming:
// no single proportional gain is both fast while loose and stable once jammed. Worse, a dense
// frictionless packing compressed at a finite rate carries a rate-dependent stress (colliding and
// sliding grains, the dashpots) that meets such a target well before it jams, and held at that
// volume it relaxes away over ~1e5 steps: measured here on 2000 spheres, a servo that regulated
// from the first time the target was met crept for 1.2e6 steps, one that first overshot to 10x the
// target for more than 2e5. So the servo compresses well past jamming, where the packing is solid
// and relaxes fast, and then lets it expand back to the target, which a jammed frictionless
// packing does elastically (make_packing also damps the particles while regulating: fire.hpp):
//  - fast: e = fast_strain_rate while the box's solid fraction is below fast_until_fraction (about
//    random loose packing, below any frictionless jamming fraction) and s below the overshoot: the
//    stress of colliding grains in a loose box is no jam;
//  - approach: e = the approach rate (at first approach_strain_rate) until the mean stress s
//    reaches overshoot_pressure (about 1e-2 E*: overlaps of about 1 % of a diameter);
//  - hold: e = 0 until the caller has seen the packing relax (release()); if s falls below P
//    meanwhile, the packing was not jammed (a false jam): back to the approach at half the rate;
//  - regulate: e = clamp((P - s + I) / (K tau), -approach rate, +approach rate), K = `modulus` the
//    packing's stress per unit strain and I = (1/tau_i) integral of (P - s) dt: a
//    proportional-integral servo whose loop time tau is a few times the time a sound wave takes to
//    cross the box, so it never outruns the packing's response. The integral term (tau_i =
//    integral_responses x tau, summed only while s is within half the target of P) takes out the
//    steady lag a proportional servo keeps while the packing slowly creeps. If s stays below
//    false_jam_fraction x P for hold_time, the packing has unjammed: back to the approach at half
//    the rate.
#include <cstddef>

#include "agglo/base/vec3.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/box.hpp"

namespace agglo {

struct BoxServoParams {
  double pressure = 1e4;              // target mean normal stress P (Pa)
  double modulus = 5e7;               // K: the jammed packing's stress per unit (axial) strain (Pa)
  double response_time = 1e-6;        // tau, the servo's loop time (s)
  double fast_strain_rate = 2e4;      // rate while loose (1/s)
  double fast_until_fraction = 0.5;   // solid fraction of the box that ends the fast phase
  double approach_strain_rate = 4e3;  // first rate of the approach, and the servo's limit (1/s)
  double overshoot_pressure = 1e6;    // mean stress that ends the approach (Pa), >= pressure
  double hold_time = 4e-6;            // how long a pressure below the floor means unjammed (s)
  double false_jam_fraction = 0.5;    // that floor, as a fraction of the target
  double integral_responses = 5.0;    // tau_i / tau; 0 = proportional only
};

enum class ServoPhase { fast, approach, hold, regulate };
const char* to_string(ServoPhase phase);

class BoxServo {
 public:
  // Adds the six walls of `box` (frictionless, at rest) to `sim`, which must not have stepped.
  BoxServo(Simulation& sim, const Box& box, const BoxServoParams& params);

  // Reads the wall forces of the last force evaluation, sets the strain rate and the walls'
  // velocities, and moves the particles by the affine part of this step. Call before every step.
  void update(Simulation& sim);
  // From hold to regulate: the caller has seen the compressed packing relax.
  void release() {
    if (phase_ == ServoPhase::hold) phase_ = ServoPhase::regulate;
  }

  const BoxServoParams& params() const { return params_; }
  ServoPhase phase() const { return phase_; }
  // Times the servo went back to the approach (see above).
  int false_jams() const { return false_jams_; }
  // The box the walls enclose now.
  Box box(const Simulation& sim) const;
  // Normal stress on each axis, the mean of its two walls' (Pa), as of the last update().
  Vec3 stress() const { return stress_; }
  double pressure() const { return (stress_.x + stress_.y + stress_.z) / 3.0; }
  // The box's strain rate, compression positive (1/s), as set by the last update().
  double strain_rate() const { return rate_; }
  // Solid volume over the box's volume, as of the last update().
  double box_packing_fraction() const { return box_fraction_; }
  // Index of the first of the six walls in sim.walls(): -x, +x, -y, +y, -z, +z.
  std::size_t first_wall() const { return first_wall_; }

  // Log strain of the box since the start, compression positive.
  double strain() const { return strain_; }

  // Normal stress on each axis from the walls' current forces (Pa).
  Vec3 measure_stress(const Simulation& sim) const;

 private:
  void back_to_approach();

  BoxServoParams params_;
  std::size_t first_wall_ = 0;
  double solid_volume_ = 0;  // (m^3)
  ServoPhase phase_ = ServoPhase::fast;
  Vec3 stress_;
  double rate_ = 0;
  double box_fraction_ = 0;
  double approach_rate_ = 0;  // (1/s)
  double low_time_ = 0;       // time spent below the floor while regulating (s)
  double integral_ = 0;       // I of the regulate phase (Pa)
  double strain_ = 0;         // log strain since the start
  int false_jams_ = 0;
};

}  // namespace agglo
