#pragma once
// The time-step limits of docs/model.md#time-step-and-stability, computed before the first step
// over every pair of sizes that can occur, and the choice of dt: the requested one if it is stable,
// else a refusal that names the limit, the particle size that sets it and the ways out; or, with
// dt = "auto", the largest safe step.
//
// Two limits:
//  - damping: explicit integration of the dashpots is stable while dt * sum(gamma)/m < 2 for every
//    particle, the sum over all the contacts it can have at once. A sphere of radius R touched by
//    spheres of radius s >= R (or walls) has at most 12 contacts (the kissing number); by smaller
//    ones at most 12 (1 - cos 30deg)/(1 - cos a), sin a = s/(R + s), the equal-sphere count scaled
//    by the solid angle each neighbour covers. The worst neighbour size is taken for each R. The
//    tangential dashpot acts on a contact point whose mobility includes spin: 1/m + R^2/I = 3.5/m
//    for a sphere, so its rate counts 3.5 times. It counts whatever the friction (at mu = 0 it
//    carries no force), so that every point of a friction sweep runs at the same step.
//  - spring: dt <= c sqrt(m*/k) for the lightest pair, c = run.spring_safety (0.1 by default: 31
//    steps a contact duration), with k = max(k_n, 3.5 k_t) (the tangential mode with spin).
// dt = "auto" takes min(dt_max, 0.8 x damping limit, spring limit).
//
// With compress.mass_scaling = "damping" the damping limit does not bind: dt = "auto" takes
// min(dt_max, spring limit), and each sphere whose own damping limit (its radius, the worst
// neighbour) is below dt / 0.8 is made heavier, mass and moment of inertia by the same factor,
// until it is not (damping_mass_scales()). Its forces keep the real masses (the capped dashpots
// their real m*): only its inertia in the kicks changes. (Taking a sphere's own dashpots, bounded
// by a scalar sum(gamma), implicitly in the kick and its neighbours' explicitly is the same as a
// kick with mass m + dt sum(gamma): this scaling is that update, with the margin of dt = "auto".)
// The spring limit stays that of the real masses, which it only makes safer.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/laws/contact_law.hpp"

namespace agglo {

inline constexpr int kMaxContacts = 12;
inline constexpr double kAutoDampingSafety = 0.8;

struct SizeClasses {
  double r_min = 0, r_max = 0;  // (m)
  double density = 0;           // (kg/m^3)
  double wall_friction = 0;     // unused: the tangential channel counts whatever the friction
  // False when no contact can carry a tangential force (a frictionless compaction, walls
  // included): the tangential channel then sets neither limit.
  bool tangential = true;
};

// A pair class (by radii) whose damping the "capped" mode lowered.
struct CappedPairClass {
  double radius_i = 0, radius_j = 0;  // (m); radius_j < 0 stands for a wall
  double gamma_n = 0, gamma_t = 0;    // the damping used (N s/m)
};

struct StabilityLimits {
  double dt_damping = 0;                        // strict bound (s)
  double radius_damping = 0;                    // radius of the particle that sets it (m)
  int contacts_damping = 0;                     // contacts assumed on that particle
  double dt_spring = 0;                         // (s)
  double radius_spring = 0;                     // (m)
  double stiffness_spring = 0;                  // k of the spring limit (N/m)
  double spring_safety = kDefaultSpringSafety;  // c of the spring limit
  double dt = 0;                                // the step taken (s)
  bool automatic = false;                       // dt = "auto"
  bool mass_scaling = false;                    // compress.mass_scaling = "damping"
  double mass_scale_max = 1;                    // largest factor given to a sphere's mass
  std::uint64_t mass_scaled_particles = 0;      // spheres made heavier
  double mass_added_fraction = 0;               // mass added, over the real total
  std::vector<CappedPairClass> capped;
  nlohmann::json to_json() const;
  // The inverse of to_json() (throws nlohmann::json exceptions on a malformed record).
  static StabilityLimits from_json(const nlohmann::json& j);
};

// The limits alone (dt left 0).
StabilityLimits stability_limits(const ContactParams& params, const SizeClasses& sizes,
                                 double spring_safety = kDefaultSpringSafety);

// The limits and the step: `requested` unset means "auto" (never above dt_max). Throws InputError
// when a requested step is not below both limits (below the spring limit alone when
// `scale_masses`: the masses then make the dashpots stable, see damping_mass_scales()).
StabilityLimits choose_time_step(const ContactParams& params, const SizeClasses& sizes,
                                 std::optional<double> requested, double dt_max,
                                 double spring_safety = kDefaultSpringSafety,
                                 bool scale_masses = false);

// The factor by which each particle's mass and moment of inertia are multiplied at step dt so that
// dt <= 0.8 x its damping limit (the margin of dt = "auto"); 1 where its real mass already allows
// dt. Also fills `limits`' mass_scale_max, mass_scaled_particles and mass_added_fraction.
std::vector<double> damping_mass_scales(const ContactParams& params, const SizeClasses& sizes,
                                        const ParticleStore& particles, double dt,
                                        StabilityLimits& limits);

}  // namespace agglo
