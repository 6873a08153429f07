#include "agglo/io/lammps_data.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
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
    out << fmt::format("{} {} xlo xhi\n", box.lo.x, box.hi.x);
    out << fmt::format("{} {} ylo yhi\n", box.lo.y, box.hi.y);
    out << fmt::format("{} {} zlo zhi\n", box.lo.z, box.hi.z);
    out << "\nAtoms # sphere\n\n";
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radius[i];
      // The density that gives back the particle's own mass.
      const double density = 1.0 / (p.inv_mass[i] * 4.0 / 3.0 * std::numbers::pi * r * r * r);
      out << fmt::format("{} 1 {} {} {} {} {}\n", p.id[i], 2.0 * r, density, p.x[i], p.y[i],
                         p.z[i]);
    }
    out << "\nVelocities\n\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << fmt::format("{} {} {} {} {} {} {}\n", p.id[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i],
                         p.wy[i], p.wz[i]);
  });
}

}  // namespace agglo::io

namespace agglo::io {

namespace {

// The words of a data-file line, its trailing "# comment" dropped.
std::vector<std::string> data_words(const std::string& line) {
  std::istringstream in(line.substr(0, line.find('#')));
  std::vector<std::string> words;
  for (std::string w; in >> w;)
    words.push_back(w);
  return words;
}

double data_number(const std::string& word, const std::string& path, int line) {
  const char* begin = word.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(value))
    throw InputError(fmt::format("{}:{}: '{}' is not a finite number", path, line, word));
  return value;
}

long long data_id(const std::string& word, const std::string& path, int line) {
  const char* begin = word.c_str();
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(begin, &end, 10);
  if (end == begin || *end != '\0' || errno == ERANGE || value <= 0)
    throw InputError(
        fmt::format("{}:{}: atom id '{}' is not a positive integer", path, line, word));
  return value;
}

}  // namespace

LammpsData read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  LammpsData data;
  long long atoms = -1;
  int box_axes = 0;
  std::unordered_map<long long, std::size_t> index;  // id -> particle
  enum class Section { header, atoms, velocities, other } section = Section::header;
  std::string line;
  int number = 0;
  std::getline(in, line);  // the title line is free text
  ++number;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<std::string> w = data_words(line);
    if (w.empty()) continue;
    if (w[0] == "Atoms") {
      // The style, when named, is the comment: "Atoms # sphere".
      const auto hash = line.find('#');
      const std::vector<std::string> style = hash == std::string::npos
                                                 ? std::vector<std::string>{}
                                                 : data_words(line.substr(hash + 1));
      if (!style.empty() && style[0] != "sphere")
        throw InputError(fmt::format("{}:{}: Atoms section of style '{}', expected sphere", path,
                                     number, style[0]));
      section = Section::atoms;
      continue;
    }
    if (w[0] == "Velocities") {
      section = Section::velocities;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(w[0][0]))) {  // a section Agglo does not use
      section = Section::other;
      continue;
    }
    switch (section) {
      case Section::header:
        if (w.size() == 2 && w[1] == "atoms") {
          atoms = data_id(w[0], path, number);
        } else if (w.size() == 4 && w[2].size() == 3 && w[2].substr(1) == "lo" &&
                   w[3] == w[2].substr(0, 1) + "hi" && w[2][0] >= 'x' && w[2][0] <= 'z') {
          const double lo = data_number(w[0], path, number), hi = data_number(w[1], path, number);
          const char axis = w[2][0];
          (axis == 'x' ? data.box.lo.x : axis == 'y' ? data.box.lo.y : data.box.lo.z) = lo;
          (axis == 'x' ? data.box.hi.x : axis == 'y' ? data.box.hi.y : data.box.hi.z) = hi;
          ++box_axes;
        }
        break;
      case Section::atoms: {
        if (w.size() != 7 && w.size() != 10)
          throw InputError(
              fmt::format("{}:{}: {} columns, expected id type diameter density x y z [ix iy iz]",
                          path, number, w.size()));
        const long long id = data_id(w[0], path, number);
        double v[5];
        for (int k = 0; k < 5; ++k)
          v[k] = data_number(w[k + 2], path, number);
        if (!(v[0] > 0.0) || !(v[1] > 0.0))
          throw InputError(fmt::format("{}:{}: diameter and density must be > 0", path, number));
        if (!index.emplace(id, data.particles.size()).second)
          throw InputError(fmt::format("{}:{}: duplicate atom id {}", path, number, id));
        data.particles.add(id, {v[2], v[3], v[4]}, 0.5 * v[0], v[1]);
        // A diameter or density at the ends of the double range gives a mass or moment of inertia
        // that overflows or vanishes: a particle no step can move, and no file can write back.
        if (const std::size_t i = data.particles.size() - 1;
            !(std::isfinite(data.particles.inv_mass[i]) && data.particles.inv_mass[i] > 0.0 &&
              std::isfinite(data.particles.inv_inertia[i]) && data.particles.inv_inertia[i] > 0.0))
          throw InputError(fmt::format(
              "{}:{}: diameter {} and density {} give a mass or moment of inertia out of range",
              path, number, w[2], w[3]));
        break;
      }
      case Section::velocities: {
        if (w.size() != 7)
          throw InputError(fmt::format("{}:{}: {} columns, expected id vx vy vz wx wy wz", path,
                                       number, w.size()));
        const long long id = data_id(w[0], path, number);
        const auto at = index.find(id);
        if (at == index.end())
          throw InputError(
              fmt::format("{}:{}: velocity of atom {}, which the Atoms section lacks (Atoms "
                          "must come first)",
                          path, number, id));
        double v[6];
        for (int k = 0; k < 6; ++k)
          v[k] = data_number(w[k + 1], path, number);
        data.particles.set_velocity(at->second, {v[0], v[1], v[2]});
        data.particles.set_angular_velocity(at->second, {v[3], v[4], v[5]});
        break;
      }
      case Section::other:
        break;
    }
  }
  if (atoms < 0) throw InputError(fmt::format("{}: no 'N atoms' line in the header", path));
  if (box_axes != 3)
    throw InputError(fmt::format("{}: the header lacks the box (xlo xhi, ylo yhi, zlo zhi)", path));
  if (static_cast<long long>(data.particles.size()) != atoms)
    throw InputError(fmt::format("{}: the header announces {} atoms, the Atoms section holds {}",
                                 path, atoms, data.particles.size()));
  return data;
}

}  // namespace agglo::io
