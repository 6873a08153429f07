#pragma once
// The .xyzr particle-set format of SPEC §7: a header line "# id x y z radius", then one particle a
// line, SI units, full double precision (%.17g), so a write then a read gives the same bits.
#include <string>

#include "agglo/particles.hpp"

namespace agglo::io {

void write_xyzr(const std::string& path, const ParticleStore& particles);

// Reads a particle set; every particle gets `density` (kg/m^3). A malformed file (missing column,
// a word that is not a number, a radius <= 0, a duplicate id, extra columns) is an InputError that
// names the file and the line.
ParticleStore read_xyzr(const std::string& path, double density);

}  // namespace agglo::io
