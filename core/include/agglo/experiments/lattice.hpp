#pragma once
// Regular scenes: the spheres of a face-centred cubic lattice inside a ball. Dense, at rest and
// exactly known, they serve tests and benchmarks as stand-ins for packed granules.
#include "agglo/engine/particles.hpp"

namespace agglo {

// Spheres of one radius (m) on an fcc lattice whose nearest neighbours overlap by `overlap` of a
// diameter (negative: a gap), those with centres within `ball_radius` (m) of a lattice site.
ParticleStore fcc_ball(double ball_radius, double radius, double overlap, double density);

}  // namespace agglo
