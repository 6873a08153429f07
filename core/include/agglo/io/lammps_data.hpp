#pragma once
// Export of a particle set to a LAMMPS data file for atom_style sphere, so the same configuration
// can be run in LAMMPS (units si): a header with the atom count, one atom type and the box, an
// "Atoms # sphere" section (id type diameter density x y z) and a "Velocities" section
// (id vx vy vz wx wy wz), full double precision. Read it with:
//   units si
//   atom_style sphere
//   boundary f f f
//   read_data FILE
#include <string>

#include "agglo/box.hpp"
#include "agglo/particles.hpp"

namespace agglo::io {

// Writes atomically. LAMMPS needs positive ids and every atom inside the box: an id <= 0 or a
// centre outside `box` is an InputError naming the particle.
void write_lammps_data(const std::string& path, const ParticleStore& particles, const Box& box,
                       const std::string& title);

}  // namespace agglo::io
