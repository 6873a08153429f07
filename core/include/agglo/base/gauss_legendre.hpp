#pragma once
// 16-point Gauss-Legendre quadrature: exact for polynomials of degree 31, and to rounding for the
// smooth integrands Agglo meets (a lens's cross-section, a bridge's decaying force).
#include <array>
#include <cstddef>

namespace agglo {

// The nodes and weights on [-1, 1], the positive half (the others are their mirror images).
inline constexpr std::array<double, 8> kGaussNodes = {
    0.0950125098376374, 0.2816035507792589, 0.4580167776572274, 0.6178762444026438,
    0.7554044083550030, 0.8656312023878318, 0.9445750230732326, 0.9894009349916499};
inline constexpr std::array<double, 8> kGaussWeights = {
    0.1894506104550685, 0.1826034150449236, 0.1691565193950025, 0.1495959888165767,
    0.1246289712555339, 0.0951585116824928, 0.0622535239386479, 0.0271524594117541};

// integral_a^b f(s) ds.
template <class F>
double gauss_legendre(double a, double b, F f) {
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double sum = 0.0;
  for (std::size_t k = 0; k < kGaussNodes.size(); ++k)
    sum += kGaussWeights[k] * (f(mid - half * kGaussNodes[k]) + f(mid + half * kGaussNodes[k]));
  return half * sum;
}

}  // namespace agglo
