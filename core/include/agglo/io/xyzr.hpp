#pragma once
// The .xyzr particle-set format of the apps (docs/apps.md, "The experiment, step by step"): a
// header line "# id x y z radius", then one particle a line, SI units, the shortest text that reads
// back to the same double (fmt's {}), so a write then a read gives the same bits.
#include <string>

#include "agglo/engine/particles.hpp"

namespace agglo::io {

void write_xyzr(const std::string& path, const ParticleStore& particles);

// Overlap allowed between two particles of a file, as a fraction of the smaller radius. A packing
// at rest under pressure P overlaps by about P d / k_n: 2e-4 of a radius at Table 1's k_n and the
// default 1e4 Pa, so 1e-2 admits packings up to about 5e5 Pa and still catches every file whose
// particles really sit inside one another (wrong units, a duplicated line, a corrupted number).
inline constexpr double kXyzrOverlapTolerance = 1e-2;

// Reads a particle set; every particle gets `density` (kg/m^3). A malformed file (missing column,
// a word that is not a number, a radius <= 0, a duplicate id, extra columns, two particles that
// overlap by more than `overlap_tolerance` of the smaller radius) is an InputError that names the
// file and the line (for an overlap: both ids and both lines). The overlap check uses the cell
// grid, O(n); a tolerance of infinity turns it off.
ParticleStore read_xyzr(const std::string& path, double density,
                        double overlap_tolerance = kXyzrOverlapTolerance);

}  // namespace agglo::io
