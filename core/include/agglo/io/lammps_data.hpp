#pragma once
// Export of a particle set to a LAMMPS data file for atom_style sphere, so the same configuration
// can be run in LAMMPS (units si): a header with the atom count, one atom type and the box, an
// "Atoms # sphere" section (id type diameter density x y z) and a "Velocities" section
// (id vx vy vz wx wy wz), full double precision. Read it with:
//   units si
//   atom_style sphere
//   boundary f f f
//   read_data FILE
// read_lammps_data() reads such a file back, velocities included (bench/compare-lammps runs one
// prepared workload in both codes from it).
#include <string>

#include "agglo/engine/particles.hpp"
#include "agglo/experiments/box.hpp"

namespace agglo::io {

// Writes atomically. LAMMPS needs positive ids and every atom inside the box: an id <= 0 or a
// centre outside `box` is an InputError naming the particle.
void write_lammps_data(const std::string& path, const ParticleStore& particles, const Box& box,
                       const std::string& title);

// A particle set read back from a LAMMPS data file: the particles with their velocities and
// angular velocities, and the box.
struct LammpsData {
  ParticleStore particles;
  Box box;
};

// Reads what write_lammps_data writes (atom_style sphere: "Atoms # sphere" with id type diameter
// density x y z, optionally followed by image flags, and an optional "Velocities" section), so a
// workload prepared once runs identically in Agglo and in LAMMPS. Each particle's mass is
// sphere_mass(diameter/2, density), as LAMMPS computes it. A malformed file (missing header count
// or box, a short or non-numeric line, a duplicate or unknown id, an atom count that does not
// match) is an InputError naming the file and the line.
LammpsData read_lammps_data(const std::string& path);

}  // namespace agglo::io
