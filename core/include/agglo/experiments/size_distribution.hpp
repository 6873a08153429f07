#pragma once
// Diameters uniform in particle volume fraction between d_min and d_max (docs/model.md#packing):
// the number density goes as d^-3, and the inverse of its cumulative distribution is
// d = (d_min^-2 - u (d_min^-2 - d_max^-2))^(-1/2) for u uniform in [0, 1).
#include <cmath>

namespace agglo {

inline double diameter_from_uniform(double u, double d_min, double d_max) {
  if (d_min == d_max) return d_max;
  const double a = 1.0 / (d_min * d_min), b = 1.0 / (d_max * d_max);
  return 1.0 / std::sqrt(a - u * (a - b));
}

}  // namespace agglo
