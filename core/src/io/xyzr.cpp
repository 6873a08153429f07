#include "agglo/io/xyzr.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_set>
#include <vector>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/experiments/overlap.hpp"
#include "agglo/io/atomic_file.hpp"

namespace agglo::io {

void write_xyzr(const std::string& path, const ParticleStore& p) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# id x y z radius\n";
    for (std::size_t i = 0; i < p.size(); ++i)
      out << fmt::format("{} {} {} {} {}\n", p.id[i], p.x[i], p.y[i], p.z[i], p.radius[i]);
  });
}

namespace {

bool parse_double(const std::string& word, double& value) {
  const char* begin = word.c_str();
  char* end = nullptr;
  errno = 0;
  value = std::strtod(begin, &end);
  return end != begin && *end == '\0' && errno != ERANGE && std::isfinite(value);
}

bool parse_id(const std::string& word, long long& value) {
  const char* begin = word.c_str();
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(begin, &end, 10);
  return end != begin && *end == '\0' && errno != ERANGE;
}

}  // namespace

ParticleStore read_xyzr(const std::string& path, double density, double overlap_tolerance) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  ParticleStore p;
  std::unordered_set<long long> ids;
  std::vector<int> lines;  // the line each particle came from
  std::string line;
  int number = 0;
  static const char* columns[] = {"id", "x", "y", "z", "radius"};
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string s; words >> s;)
      w.push_back(s);
    if (w.size() < 5)
      throw InputError(fmt::format("{}:{}: missing column '{}' (expected: id x y z radius)", path,
                                   number, columns[w.size()]));
    if (w.size() > 5)
      throw InputError(
          fmt::format("{}:{}: {} columns, expected 5 (id x y z radius)", path, number, w.size()));
    long long id = 0;
    if (!parse_id(w[0], id))
      throw InputError(fmt::format("{}:{}: id '{}' is not an integer", path, number, w[0]));
    double v[4];
    for (int k = 0; k < 4; ++k)
      if (!parse_double(w[k + 1], v[k]))
        throw InputError(fmt::format("{}:{}: {} '{}' is not a finite number", path, number,
                                     columns[k + 1], w[k + 1]));
    if (!(v[3] > 0.0))
      throw InputError(fmt::format("{}:{}: radius {} must be > 0", path, number, w[4]));
    if (!ids.insert(id).second)
      throw InputError(fmt::format("{}:{}: duplicate id {}", path, number, id));
    p.add(id, {v[0], v[1], v[2]}, v[3], density);
    lines.push_back(number);
  }
  if (in.bad()) throw InputError(fmt::format("{}: read error", path));
  if (p.empty()) throw InputError(fmt::format("{}: no particles", path));
  if (std::isfinite(overlap_tolerance)) {
    if (const auto o = first_overlap(p, overlap_tolerance)) {
      const double smaller = std::min(p.radius[o->first], p.radius[o->second]);
      throw InputError(fmt::format(
          "{}:{}: particle {} overlaps particle {} (line {}) by {:.3g} m, {:.3g} of the smaller "
          "radius (at most {:g} allowed)",
          path, lines[o->second], p.id[o->second], p.id[o->first], lines[o->first], o->depth,
          o->depth / smaller, overlap_tolerance));
    }
  }
  return p;
}

}  // namespace agglo::io
