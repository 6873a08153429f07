#include "agglo/measures/geometry.hpp"

#include "agglo/base/gauss_legendre.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace agglo {

double sphere_volume(double r) {
  return 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

double sphere_cap_volume(double r, double h) {
  h = std::clamp(h, 0.0, 2.0 * r);
  return std::numbers::pi * h * h * (3.0 * r - h) / 3.0;
}

namespace {

// Area of {x <= u, y <= v} inside the disc of radius rho centred at the origin: the integral over
// x of the chord's part below y = v, with the closed form S(x) of the integral of the half chord.
double disc_quadrant_area(double rho, double u, double v) {
  if (rho <= 0.0 || u <= -rho || v <= -rho) return 0.0;
  const double r2 = rho * rho;
  auto half = [&](double x) {  // integral of sqrt(rho^2 - t^2) dt from -rho to x
    x = std::clamp(x, -rho, rho);
    return 0.5 * (x * std::sqrt(std::max(0.0, r2 - x * x)) + r2 * std::asin(x / rho)) +
           0.25 * std::numbers::pi * r2;
  };
  const double U = std::min(u, rho);
  if (v >= rho) return 2.0 * half(U);
  const double w = std::sqrt(r2 - v * v);  // |x| < w: the line y = v cuts the chord
  double area = 0.0;
  if (U > -w) {  // the middle stretch: chord from -s up to v
    const double b = std::min(U, w);
    area += half(b) - half(-w) + v * (b + w);
  }
  if (v > 0.0) {  // outside the middle stretch the whole chord lies below y = v
    area += 2.0 * half(std::min(U, -w));
    if (U > w) area += 2.0 * (half(U) - half(w));
  }
  return area;
}

// Area of the rectangle [x0, x1] x [y0, y1] inside the disc of radius rho centred at the origin.
double disc_rectangle_area(double rho, double x0, double x1, double y0, double y1) {
  return disc_quadrant_area(rho, x1, y1) - disc_quadrant_area(rho, x0, y1) -
         disc_quadrant_area(rho, x1, y0) + disc_quadrant_area(rho, x0, y0);
}

}  // namespace

double sphere_box_volume(Vec3 c, double r, const Box& box) {
  const double x0 = box.lo.x - c.x, x1 = box.hi.x - c.x;
  const double y0 = box.lo.y - c.y, y1 = box.hi.y - c.y;
  const double z0 = box.lo.z - c.z, z1 = box.hi.z - c.z;
  if (x1 <= -r || x0 >= r || y1 <= -r || y0 >= r || z1 <= -r || z0 >= r) return 0.0;
  const bool inside_x = x0 <= -r && x1 >= r, inside_y = y0 <= -r && y1 >= r;
  const double za = std::max(z0, -r), zb = std::min(z1, r);
  if (inside_x && inside_y)  // only z-faces cut it: a slab of the sphere, two caps apart
    return sphere_volume(r) - sphere_cap_volume(r, r + za) - sphere_cap_volume(r, r - zb);

  // Heights where the cut disc's radius passes a side or a corner of the rectangle: between them
  // the area is smooth in z.
  std::vector<double> cuts = {za, zb};
  const double sides[4] = {x0, x1, y0, y1};
  auto add_cut = [&](double reach) {
    if (reach >= r) return;
    const double z = std::sqrt(r * r - reach * reach);
    for (double s : {-z, z})
      if (s > za && s < zb) cuts.push_back(s);
  };
  for (double s : sides)
    add_cut(std::abs(s));
  for (double sx : {x0, x1})
    for (double sy : {y0, y1})
      add_cut(std::hypot(sx, sy));
  std::sort(cuts.begin(), cuts.end());

  // On each piece z = a + (b - a)(3t^2 - 2t^3), t in [0, 1]: the area's (z - a)^(3/2) kinks
  // where the disc starts to cross a side become smooth in t, so Gauss-Legendre converges fast.
  double volume = 0.0;
  for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
    const double a = cuts[k], length = cuts[k + 1] - cuts[k];
    if (length <= 0.0) continue;
    for (std::size_t q = 0; q < kGaussNodes.size(); ++q)
      for (double sign : {-1.0, 1.0}) {
        const double t = 0.5 * (1.0 + sign * kGaussNodes[q]);
        const double z = a + length * t * t * (3.0 - 2.0 * t);
        const double jacobian = 6.0 * t * (1.0 - t) * length;
        const double rho = std::sqrt(std::max(0.0, r * r - z * z));
        volume += 0.5 * kGaussWeights[q] * jacobian * disc_rectangle_area(rho, x0, x1, y0, y1);
      }
  }
  return volume;
}

}  // namespace agglo
