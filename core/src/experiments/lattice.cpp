#include "agglo/experiments/lattice.hpp"

#include <cmath>

namespace agglo {

ParticleStore fcc_ball(double ball_radius, double radius, double overlap, double density) {
  const double a = 2.0 * radius * (1.0 - overlap) * std::sqrt(2.0);  // cube edge
  const int cells = static_cast<int>(std::ceil(ball_radius / a)) + 1;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  ParticleStore p;
  std::int64_t id = 0;
  for (int i = -cells; i <= cells; ++i)
    for (int j = -cells; j <= cells; ++j)
      for (int k = -cells; k <= cells; ++k)
        for (const auto& b : basis) {
          const Vec3 x{a * (i + b[0]), a * (j + b[1]), a * (k + b[2])};
          if (norm(x) <= ball_radius) p.add(id++, x, radius, density);
        }
  return p;
}

}  // namespace agglo
