#pragma once
// Planar walls (platens, box walls): a plane moving with a prescribed velocity. Particles meet a
// wall as a partner of infinite mass and radius, with the contact laws of
// docs/model.md#contact-forces (dry: no liquid).
#include <cstdint>
#include <string>
#include <vector>

#include "agglo/base/aligned.hpp"
#include "agglo/base/vec3.hpp"

namespace agglo {

struct PlanarWall {
  std::string name;
  Vec3 point;     // a point of the plane (m)
  Vec3 normal;    // unit normal, pointing towards the particles
  Vec3 velocity;  // prescribed velocity (m/s)
  // The velocity, at the wall, of a homogeneous (affine) motion that carries the particles
  // outside their stored velocities (m/s): the box servo strains positions affinely, so a particle
  // at rest in that frame moves with the wall and its dashpot must see no relative motion. The
  // contact sees the wall move at velocity - frame_velocity. Zero for platens; the box servo sets
  // it before every step, so it is no state (not checkpointed).
  Vec3 frame_velocity;
  double friction = 0;  // Coulomb coefficient at this wall
  Vec3 force;           // force the particles exert on the wall at the last evaluation (N)

  // Signed gap between the wall and a sphere (m): negative when overlapping.
  double gap(Vec3 centre, double radius) const { return dot(centre - point, normal) - radius; }
};

// The per-particle state of one wall's contacts: tangential spring, and the force each particle
// exerts on the wall (kept per particle so the wall's total is summed in a fixed order).
struct WallContacts {
  AlignedVector<double> spring_x, spring_y, spring_z;  // (m)
  AlignedVector<double> force_x, force_y, force_z;     // (N)
  void resize(std::size_t particles) {
    for (auto* f : {&spring_x, &spring_y, &spring_z, &force_x, &force_y, &force_z})
      f->assign(particles, 0.0);
  }
};

// The particles that may touch one wall before the list is next made: those within two skins of
// it. Made again whenever the pair list is rebuilt (a particle moved skin/2) and whenever the wall
// itself has moved skin/2 or turned, so a wall visits a few hundred particles, not all of them.
struct WallCandidates {
  std::vector<int> particles;    // ascending
  Vec3 point, normal;            // the wall when the list was made
  std::uint64_t list_build = 0;  // PairList::builds() when it was made; 0: never
  std::size_t particle_count = 0;
};

}  // namespace agglo
