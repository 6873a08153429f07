#include "agglo/io/lammps_data.hpp"

#include <numbers>

#include <fmt/format.h>

#include "agglo/errors.hpp"
#include "agglo/io/atomic_file.hpp"

namespace agglo::io {

void write_lammps_data(const std::string& path, const ParticleStore& p, const Box& box,
                       const std::string& title) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] <= 0)
      throw InputError(
          fmt::format("{}: particle id {} is not positive, as LAMMPS requires", path, p.id[i]));
    const Vec3 x = p.position(i);
    if (!(x.x >= box.lo.x && x.x <= box.hi.x && x.y >= box.lo.y && x.y <= box.hi.y &&
          x.z >= box.lo.z && x.z <= box.hi.z))
      throw InputError(fmt::format("{}: particle {} lies outside the box", path, p.id[i]));
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "LAMMPS data file (atom_style sphere, units si): " << title << "\n\n";
    out << fmt::format("{} atoms\n1 atom types\n\n", p.size());
    out << fmt::format("{:.17g} {:.17g} xlo xhi\n", box.lo.x, box.hi.x);
    out << fmt::format("{:.17g} {:.17g} ylo yhi\n", box.lo.y, box.hi.y);
    out << fmt::format("{:.17g} {:.17g} zlo zhi\n", box.lo.z, box.hi.z);
    out << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radius[i];
      // The density that gives back the particle's own mass.
      const double density = 1.0 / (p.inv_mass[i] * 4.0 / 3.0 * std::numbers::pi * r * r * r);
      out << fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], 2.0 * r,
                         density, p.x[i], p.y[i], p.z[i]);
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i], p.vx[i],
                         p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]);
  });
}

}  // namespace agglo::io
