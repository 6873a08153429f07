#include "agglo/experiments/box.hpp"

#include <algorithm>
#include <limits>

namespace agglo {

Box bounding_box(const ParticleStore& p) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Box b{{inf, inf, inf}, {-inf, -inf, -inf}};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    b.lo = {std::min(b.lo.x, p.x[i] - r), std::min(b.lo.y, p.y[i] - r),
            std::min(b.lo.z, p.z[i] - r)};
    b.hi = {std::max(b.hi.x, p.x[i] + r), std::max(b.hi.y, p.y[i] + r),
            std::max(b.hi.z, p.z[i] + r)};
  }
  return b;
}

}  // namespace agglo
