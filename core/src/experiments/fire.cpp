#include "agglo/experiments/fire.hpp"

#include <cmath>

#include "agglo/base/reduce.hpp"

namespace agglo {

namespace {

struct Sums {
  double power = 0;       // F.v + T.w (W)
  double v2 = 0, f2 = 0;  // |v|^2, |F|^2 over all particles
  double w2 = 0, t2 = 0;  // |w|^2, |T|^2
  Sums& operator+=(const Sums& o) {
    power += o.power;
    v2 += o.v2;
    f2 += o.f2;
    w2 += o.w2;
    t2 += o.t2;
    return *this;
  }
};

}  // namespace

Fire::Fire(const FireParams& params) : params_(params), mixing_(params.mixing_start) {}

void Fire::apply(ParticleStore& p) {
  const std::size_t n = p.size();
  const Sums s = ordered_sum<Sums>(n, [&](std::size_t i) {
    return Sums{p.fx[i] * p.vx[i] + p.fy[i] * p.vy[i] + p.fz[i] * p.vz[i] + p.tx[i] * p.wx[i] +
                    p.ty[i] * p.wy[i] + p.tz[i] * p.wz[i],
                p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i],
                p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i],
                p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i],
                p.tx[i] * p.tx[i] + p.ty[i] * p.ty[i] + p.tz[i] * p.tz[i]};
  });
  if (!(s.power > 0.0)) {
    if (s.v2 > 0.0 || s.w2 > 0.0) {
#pragma omp parallel for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        p.vx[i] = p.vy[i] = p.vz[i] = 0.0;
        p.wx[i] = p.wy[i] = p.wz[i] = 0.0;
      }
      ++resets_;
    }
    mixing_ = params_.mixing_start;
    downhill_ = 0;
    return;
  }
  const double a = mixing_;
  const double bv = s.f2 > 0.0 ? a * std::sqrt(s.v2 / s.f2) : 0.0;
  const double bw = s.t2 > 0.0 ? a * std::sqrt(s.w2 / s.t2) : 0.0;
  const double keep = 1.0 - a;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] = keep * p.vx[i] + bv * p.fx[i];
    p.vy[i] = keep * p.vy[i] + bv * p.fy[i];
    p.vz[i] = keep * p.vz[i] + bv * p.fz[i];
    p.wx[i] = keep * p.wx[i] + bw * p.tx[i];
    p.wy[i] = keep * p.wy[i] + bw * p.ty[i];
    p.wz[i] = keep * p.wz[i] + bw * p.tz[i];
  }
  if (++downhill_ > params_.min_downhill) mixing_ *= params_.mixing_decay;
}

}  // namespace agglo
