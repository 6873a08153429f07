#pragma once
// The force phase of a step: a kernel over pairs that writes each pair's force to its pair row
// (no atomics, no scatter), a gather that sums each particle's pairs in a fixed order, and the wall
// contacts. Per-pair forces are kept: the stress, the force chains and the VTK output read them.
#include <vector>

#include "agglo/base/vec3.hpp"

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/contacts.hpp"
#include "agglo/engine/neighbors.hpp"
#include "agglo/engine/pair_coefficients.hpp"
#include "agglo/engine/particles.hpp"
#include "agglo/engine/walls.hpp"

namespace agglo {

// A pair's force row (PairForces::force_rows): fx, fy, fz, tx, ty, tz, f_n, f_c.
constexpr std::size_t kPairRow = 8;

struct PairForces {
  // Each pair's forces as one 64-byte row, in the order of kPairRow: what the gather reads. A
  // particle's pairs with a smaller partner lie anywhere in the list; in rows each costs the
  // gather one cache line, where six arrays cost six. Read them through the accessors below.
  AlignedVector<double> force_rows;
  AlignedVector<double> nx, ny, nz;     // unit normal from i to j
  AlignedVector<double> gap;            // h (m)
  AlignedVector<std::uint8_t> sliding;  // 1 where the Coulomb threshold was reached
  // The kernel's copy of the particles, one 128-byte row each (position, radius, velocity, 1/m,
  // spin), made anew by every compute_pair_forces(): what it reads of two particles sits in four
  // cache lines, not twenty. The walls read their candidates from them too.
  AlignedVector<double> particle_rows;
  void resize(std::size_t pairs, std::size_t particles);

  // Total force on the pair's second particle j (N); its first particle i takes the opposite.
  Vec3 force(std::size_t q) const {
    const double* r = force_rows.data() + kPairRow * q;
    return {r[0], r[1], r[2]};
  }
  // n x f_t: the torque on i is -R_i (n x f_t), on j -R_j (n x f_t).
  Vec3 torque_lever(std::size_t q) const {
    const double* r = force_rows.data() + kPairRow * q;
    return {r[3], r[4], r[5]};
  }
  // f_n = f_e + f_d + f_c (N), repulsive positive.
  double normal(std::size_t q) const { return force_rows[kPairRow * q + 6]; }
  // f_c (N), <= 0.
  double capillary(std::size_t q) const { return force_rows[kPairRow * q + 7]; }
};

// Evaluates every pair's force at the current positions and velocities: the contact force
// (spring, dashpots, friction) of docs/model.md#contact-forces, then the capillary force of each
// liquid bond (eq. 2-4) at the gap just found. The tangential springs advance by v_t * spring_dt
// (dt in a step; 0 when only priming the forces of a new scene). `coefficients` must be up to date
// with `pairs` (PairCoefficients::update) and `out` sized to it.
void compute_pair_forces(const ParticleStore& particles, const PairList& pairs,
                         const PairCoefficients& coefficients, PairState& state,
                         const ContactParams& params, double spring_dt, PairForces& out);

// The per-particle phases below run, inside a parallel region, on the calling thread's share of
// the particles (base/thread_share.hpp) and end without a barrier: each thread's particles go
// through the gather, the walls, the body force and the kick in that order, and what a phase
// reads of another thread's particles (the pair forces) was written before the pair kernel's
// barrier. Outside a region they run on every particle.

// Sets every particle's force and torque to the sum of its pairs', in ascending pair order.
void gather_pair_forces(ParticleStore& particles, const PairList& pairs, const PairForces& forces);

// Brings each wall's candidate list up to date with the particles, the pair list and the wall
// (see WallCandidates); particles that leave a list have their contact state zeroed.
void update_wall_candidates(const ParticleStore& particles, const PairList& pairs,
                            const std::vector<PlanarWall>& walls,
                            std::vector<WallContacts>& contacts,
                            std::vector<WallCandidates>& candidates);

// Adds the wall contacts of the candidates to the particles' forces and torques, wall by wall,
// and keeps each contact's force on the wall in `contacts`. Reads the particles through the rows
// of `forces`, so it runs after compute_pair_forces() of the same step.
void add_wall_forces(ParticleStore& particles, const PairForces& forces,
                     std::vector<PlanarWall>& walls, std::vector<WallContacts>& contacts,
                     const std::vector<WallCandidates>& candidates, const ContactParams& params,
                     double spring_dt);

// Sets each wall's total force from its contacts' (after add_wall_forces, outside the region).
void sum_wall_forces(std::vector<PlanarWall>& walls, const std::vector<WallContacts>& contacts,
                     const std::vector<WallCandidates>& candidates);

// Adds m g to every particle's force.
void add_body_acceleration(ParticleStore& particles, Vec3 acceleration);

}  // namespace agglo
