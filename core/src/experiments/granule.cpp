#include "agglo/experiments/granule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "agglo/base/errors.hpp"
#include "agglo/base/reduce.hpp"
#include "agglo/setup/cost_estimate.hpp"

namespace agglo {

double sphere_intersection_volume(double big, double small, double d) {
  const double pi = std::numbers::pi;
  if (big < small) std::swap(big, small);
  if (d >= big + small) return 0.0;
  if (d <= big - small) return 4.0 / 3.0 * pi * small * small * small;
  // Two spherical caps (the lens): V = pi (R + r - d)^2 (d^2 + 2 d r - 3 r^2 + 2 d R + 6 r R - 3
  // R^2) / (12 d).
  const double s = big + small - d;
  return pi * s * s *
         (d * d + 2 * d * small - 3 * small * small + 2 * d * big + 6 * small * big -
          3 * big * big) /
         (12.0 * d);
}

double packing_fraction_in_sphere(const ParticleStore& p, Vec3 centre, double radius) {
  if (!(radius > 0.0)) return 0.0;
  const double solid = ordered_sum<double>(p.size(), [&](std::size_t i) {
    return sphere_intersection_volume(radius, p.radius[i], norm(p.position(i) - centre));
  });
  return solid / (4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
}

double granule_height(const ParticleStore& p) {
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, p.z[i] - p.radius[i]);
    hi = std::max(hi, p.z[i] + p.radius[i]);
  }
  return p.empty() ? 0.0 : hi - lo;
}

GranuleMeasures granule_measures(const ParticleStore& p) {
  return granule_measures(p, granule_height(p));
}

GranuleMeasures granule_measures(const ParticleStore& p, double diameter) {
  GranuleMeasures m;
  if (p.empty()) return m;
  Vec3 c{};
  double sum_r = 0, sum_r3 = 0, sum_r4 = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    c += p.position(i);
    const double r = p.radius[i], r3 = r * r * r;
    sum_r += r;
    sum_r3 += r3;
    sum_r4 += r3 * r;
  }
  const double n = static_cast<double>(p.size());
  m.centre = (1.0 / n) * c;
  m.diameter = diameter;
  m.mean_radius = sum_r / n;
  m.volume_mean_radius = sum_r4 / sum_r3;
  m.size_ratio = p.max_radius() / p.min_radius();
  m.packing_fraction =
      packing_fraction_in_sphere(p, m.centre, 0.5 * m.diameter - 2.0 * p.max_radius());
  const double solid = 4.0 / 3.0 * std::numbers::pi * sum_r3;
  m.packing_fraction_outer = solid / (std::numbers::pi / 6.0 * std::pow(m.diameter, 3));
  return m;
}

namespace {
constexpr double kBoxPackingFraction = 0.62, kCorePackingFraction = 0.64;
}

GranuleFit granule_fit(std::size_t granule_particles, std::size_t packing_particles, double d_max,
                       double size_ratio) {
  const double volume = mean_particle_volume(d_max, size_ratio);
  const double d_min = d_max / size_ratio;
  // The volume-mean radius (docs/model.md#reference-stress).
  const double shell = (d_min + d_max) / 4.0;
  GranuleFit f;
  f.granule_radius = std::cbrt(3.0 * static_cast<double>(granule_particles) * volume /
                               (4.0 * std::numbers::pi * kCorePackingFraction)) +
                     shell;
  f.room = 0.5 * std::cbrt(static_cast<double>(packing_particles) * volume / kBoxPackingFraction);
  f.needed = f.granule_radius + d_max;
  f.fits = f.room >= f.needed;
  const double smallest = kBoxPackingFraction * std::pow(2.0 * f.needed, 3) / volume;
  f.smallest_packing = static_cast<std::size_t>(std::ceil(smallest / 100.0)) * 100;
  return f;
}

void check_granule_fits(std::size_t granule_particles, std::size_t packing_particles, double d_max,
                        const std::vector<double>& size_ratios) {
  for (const double ratio : size_ratios) {
    const GranuleFit f = granule_fit(granule_particles, packing_particles, d_max, ratio);
    if (f.fits) continue;
    throw InputError(fmt::format(
        "pack.particles = {} is too few for granule.particles = {} at size ratio {}: the granule "
        "(radius about {:.3g} m) would come within one largest diameter ({:.3g} m) of the "
        "packing's walls (half-width about {:.3g} m); set pack.particles to at least {} (or make "
        "the granule smaller)",
        packing_particles, granule_particles, ratio, f.granule_radius, d_max, f.room,
        f.smallest_packing));
  }
}

Extraction extract_granule(const ParticleStore& packing, std::size_t count, double tolerance,
                           const std::string& origin) {
  if (count > packing.size())
    throw InputError(fmt::format("{}: holds {} particles, fewer than granule.particles = {}",
                                 origin, packing.size(), count));
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const double r = packing.radius[i];
    lo = {std::min(lo.x, packing.x[i] - r), std::min(lo.y, packing.y[i] - r),
          std::min(lo.z, packing.z[i] - r)};
    hi = {std::max(hi.x, packing.x[i] + r), std::max(hi.y, packing.y[i] + r),
          std::max(hi.z, packing.z[i] + r)};
  }
  const Vec3 centre = 0.5 * (lo + hi);
  // Each particle lies whole inside a sphere of radius R from R = |x - c| + r on: sorting these
  // gives the count for every R at once, and bisection on the sorted list is exact.
  std::vector<double> reach(packing.size());
  for (std::size_t i = 0; i < packing.size(); ++i)
    reach[i] = norm(packing.position(i) - centre) + packing.radius[i];
  std::vector<double> sorted = reach;
  std::sort(sorted.begin(), sorted.end());
  // The smallest R holding `count` particles (exact: no bisection needed on the sorted list).
  double radius = sorted[count - 1];
  const auto held = [&](double r) {
    return static_cast<std::size_t>(std::upper_bound(sorted.begin(), sorted.end(), r) -
                                    sorted.begin());
  };
  const std::size_t got = held(radius);
  if (std::abs(static_cast<double>(got) - static_cast<double>(count)) >
      tolerance * static_cast<double>(count))
    throw InputError(fmt::format("{}: no sphere holds {} particles within {:.0f} % (got {})",
                                 origin, count, 100 * tolerance, got));
  const double d_max = 2.0 * packing.max_radius();
  const double room = std::min({centre.x - lo.x, centre.y - lo.y, centre.z - lo.z});
  if (radius + d_max > room) {
    // The box's half-width grows as the cube root of its particle count.
    const double scale = std::pow((radius + d_max) / room, 3);
    const auto smallest = static_cast<std::size_t>(
        std::ceil(static_cast<double>(packing.size()) * scale / 100.0) * 100);
    throw InputError(fmt::format(
        "{}: a granule of {} particles (radius {:.3g} m) would come within one largest diameter "
        "({:.3g} m) of the packing's walls (half-width {:.3g} m): make the packing larger "
        "(pack.particles = {} here; about {} would fit) or the granule smaller",
        origin, count, radius, d_max, room, packing.size(), smallest));
  }

  Extraction e;
  e.radius = radius;
  e.centre = centre;
  for (std::size_t i = 0; i < packing.size(); ++i) {
    if (reach[i] > radius) continue;
    e.granule.add(packing.id[i], packing.position(i) - centre, packing.radius[i], 1.0);
    const std::size_t k = e.granule.size() - 1;
    e.granule.inv_mass[k] = packing.inv_mass[i];
    e.granule.inv_inertia[k] = packing.inv_inertia[i];
  }
  // Recentre on the centroid, so the granule sits at the origin however the cut fell.
  Vec3 c{};
  for (std::size_t i = 0; i < e.granule.size(); ++i)
    c += e.granule.position(i);
  c = (1.0 / static_cast<double>(e.granule.size())) * c;
  for (std::size_t i = 0; i < e.granule.size(); ++i)
    e.granule.set_position(i, e.granule.position(i) - c);
  return e;
}

}  // namespace agglo
