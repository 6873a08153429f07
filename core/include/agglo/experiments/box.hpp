#pragma once
// An axis-aligned box (m): the walls of a packing, or the extent of a particle set.
#include "agglo/base/vec3.hpp"
#include "agglo/engine/particles.hpp"

namespace agglo {

struct Box {
  Vec3 lo, hi;  // (m)
  Vec3 size() const { return hi - lo; }
  Vec3 centre() const { return 0.5 * (lo + hi); }
  double volume() const {
    const Vec3 s = size();
    return s.x * s.y * s.z;
  }
};

// The smallest box holding every sphere whole (centre +- radius).
Box bounding_box(const ParticleStore& particles);

}  // namespace agglo
