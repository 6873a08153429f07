#include "agglo/forces.hpp"

#include <cmath>

#include "agglo/contact_law.hpp"
#include "agglo/reduce.hpp"

namespace agglo {

void PairForces::resize(std::size_t pairs) {
  for (auto* f : {&fx, &fy, &fz, &nx, &ny, &nz, &tx, &ty, &tz, &normal, &capillary, &gap})
    f->resize(pairs);
  sliding.resize(pairs);
}

void compute_pair_forces(const ParticleStore& p, const PairList& pairs, PairState& state,
                         const ContactParams& c, double spring_dt, PairForces& out) {
  const std::size_t np = pairs.size();
  out.resize(np);
  // Raw restrict pointers: through the vectors (and the byte-wide `sliding` store, which may alias
  // anything) the compiler would reload every array's base address for every pair.
  const int* __restrict first = pairs.first.data();
  const int* __restrict second = pairs.second.data();
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict wx = p.wx.data();
  const double* __restrict wy = p.wy.data();
  const double* __restrict wz = p.wz.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict inv_mass = p.inv_mass.data();
  const double* __restrict bond_volume = state.bond_volume.data();
  double* __restrict spring_x = state.spring_x.data();
  double* __restrict spring_y = state.spring_y.data();
  double* __restrict spring_z = state.spring_z.data();
  double* __restrict fx = out.fx.data();
  double* __restrict fy = out.fy.data();
  double* __restrict fz = out.fz.data();
  double* __restrict nx = out.nx.data();
  double* __restrict ny = out.ny.data();
  double* __restrict nz = out.nz.data();
  double* __restrict tx = out.tx.data();
  double* __restrict ty = out.ty.data();
  double* __restrict tz = out.tz.data();
  double* __restrict normal = out.normal.data();
  double* __restrict capillary = out.capillary.data();
  double* __restrict gap = out.gap.data();
  std::uint8_t* __restrict sliding = out.sliding.data();
#pragma omp parallel for schedule(static)
  for (std::size_t q = 0; q < np; ++q) {
    const int i = first[q], j = second[q];
    const double ri = radius[i], rj = radius[j];
    const Vec3 d{x[j] - x[i], y[j] - y[i], z[j] - z[i]};
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const double h = dist - ri - rj;
    nx[q] = n.x;
    ny[q] = n.y;
    nz[q] = n.z;
    gap[q] = h;
    tx[q] = ty[q] = tz[q] = 0.0;
    sliding[q] = 0;

    if (!(h < 0.0)) {
      // Apart (a third or more of the listed pairs): no spring, no dashpot, no friction, at most
      // a liquid bridge's pull along n. The spring of a pair out of contact is zero (SPEC §2).
      spring_x[q] = spring_y[q] = spring_z[q] = 0.0;
      const double vb = bond_volume[q];
      const double fc = vb > 0.0 ? capillary_force_of_bond(c.kappa, ri, rj, h, vb, c.contact_angle,
                                                           c.lambda_prefactor)
                                 : 0.0;
      // The same arithmetic as the contact path with f_e = f_d = f_t = 0, so even the signs of
      // zeros are those it would give.
      const double fn = 0.0 + fc;
      fx[q] = fn * n.x + 0.0;
      fy[q] = fn * n.y + 0.0;
      fz[q] = fn * n.z + 0.0;
      normal[q] = fn;
      capillary[q] = fc;
      continue;
    }

    // Velocity of j relative to i at the contact point (SPEC §1).
    const Vec3 wi{wx[i], wy[i], wz[i]}, wj{wx[j], wy[j], wz[j]};
    const Vec3 vc = Vec3{vx[j] - vx[i], vy[j] - vy[i], vz[j] - vz[i]} - cross(rj * wj + ri * wi, n);
    const double vn = dot(vc, n);
    const Vec3 vt = vc - vn * n;

    const double m_eff = 1.0 / (inv_mass[i] + inv_mass[j]);
    const double gn = pair_damping(c.damping, c.gamma_n, c.damping_ratio, c.k_n, m_eff);
    const double gt = pair_damping(c.damping, c.gamma_t, c.damping_ratio, c.k_n, m_eff);
    const double fe = normal_elastic(c.k_n, h);
    const double fd = normal_damping(gn, vn, h);
    const double vb = bond_volume[q];
    const double fc = vb > 0.0 ? capillary_force_of_bond(c.kappa, ri, rj, h, vb, c.contact_angle,
                                                         c.lambda_prefactor)
                               : 0.0;

    const Vec3 old{spring_x[q], spring_y[q], spring_z[q]};
    const Vec3 trial = spring_onto_tangent_plane(old, n) + spring_dt * vt;
    const TangentialForce t = tangential_force(c.k_t, gt, c.friction, fe + fd, trial, vt);
    spring_x[q] = t.spring.x;
    spring_y[q] = t.spring.y;
    spring_z[q] = t.spring.z;

    const double fn = fe + fd + fc;
    const Vec3 f = fn * n + t.force;
    const Vec3 nxft = cross(n, t.force);
    fx[q] = f.x;
    fy[q] = f.y;
    fz[q] = f.z;
    tx[q] = nxft.x;
    ty[q] = nxft.y;
    tz[q] = nxft.z;
    normal[q] = fn;
    capillary[q] = fc;
    sliding[q] = t.sliding ? 1 : 0;
  }
}

void gather_pair_forces(ParticleStore& p, const PairList& pairs, const PairForces& f) {
  const std::size_t n = p.size();
  const int* __restrict start = pairs.gather_start.data();
  const int* __restrict pair = pairs.gather_pair.data();
  const auto* __restrict side = pairs.gather_side.data();
  const double* __restrict fx = f.fx.data();
  const double* __restrict fy = f.fy.data();
  const double* __restrict fz = f.fz.data();
  const double* __restrict tx = f.tx.data();
  const double* __restrict ty = f.ty.data();
  const double* __restrict tz = f.tz.data();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int q = pair[e];
      // The pair's force acts on its second particle; its first particle takes the opposite.
      const double sign = side[e] ? 1.0 : -1.0;
      sfx += sign * fx[q];
      sfy += sign * fy[q];
      sfz += sign * fz[q];
      stx += tx[q];
      sty += ty[q];
      stz += tz[q];
    }
    const double r = p.radius[i];
    p.fx[i] = sfx;
    p.fy[i] = sfy;
    p.fz[i] = sfz;
    p.tx[i] = -r * stx;
    p.ty[i] = -r * sty;
    p.tz[i] = -r * stz;
  }
}

namespace {

struct WallSum {
  double x = 0, y = 0, z = 0;
  WallSum& operator+=(const WallSum& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
};

}  // namespace

void add_wall_forces(ParticleStore& p, std::vector<PlanarWall>& walls,
                     std::vector<WallContacts>& contacts, const ContactParams& c,
                     double spring_dt) {
  const std::size_t n = p.size();
  for (std::size_t w = 0; w < walls.size(); ++w) {
    PlanarWall& wall = walls[w];
    WallContacts& wc = contacts[w];
    // Seen from the particle (i), the wall (j) lies along -normal.
    const Vec3 nw = -wall.normal;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const double r = p.radius[i];
      const double h = wall.gap(p.position(i), r);
      if (!(h < 0.0)) {
        // Almost every particle is away from a given wall: read its zeros rather than write
        // them again every step (6 stores per particle and wall would dominate this loop).
        if (wc.spring_x[i] != 0.0 || wc.spring_y[i] != 0.0 || wc.spring_z[i] != 0.0 ||
            wc.force_x[i] != 0.0 || wc.force_y[i] != 0.0 || wc.force_z[i] != 0.0) {
          wc.spring_x[i] = wc.spring_y[i] = wc.spring_z[i] = 0.0;
          wc.force_x[i] = wc.force_y[i] = wc.force_z[i] = 0.0;
        }
        continue;
      }
      const Vec3 vc = wall.velocity - p.velocity(i) - cross(r * p.angular_velocity(i), nw);
      const double vn = dot(vc, nw);
      const Vec3 vt = vc - vn * nw;
      const double m = 1.0 / p.inv_mass[i];
      const double gn = pair_damping(c.damping, c.gamma_n, c.damping_ratio, c.k_n, m);
      const double gt = pair_damping(c.damping, c.gamma_t, c.damping_ratio, c.k_n, m);
      const double fe = normal_elastic(c.k_n, h);
      const double fd = normal_damping(gn, vn, h);
      const Vec3 old{wc.spring_x[i], wc.spring_y[i], wc.spring_z[i]};
      const Vec3 spring = spring_onto_tangent_plane(old, nw) + spring_dt * vt;
      const TangentialForce t = tangential_force(c.k_t, gt, wall.friction, fe + fd, spring, vt);
      wc.spring_x[i] = t.spring.x;
      wc.spring_y[i] = t.spring.y;
      wc.spring_z[i] = t.spring.z;
      const Vec3 on_wall = (fe + fd) * nw + t.force;
      wc.force_x[i] = on_wall.x;
      wc.force_y[i] = on_wall.y;
      wc.force_z[i] = on_wall.z;
      const Vec3 torque = -r * cross(nw, t.force);
      p.fx[i] -= on_wall.x;
      p.fy[i] -= on_wall.y;
      p.fz[i] -= on_wall.z;
      p.tx[i] += torque.x;
      p.ty[i] += torque.y;
      p.tz[i] += torque.z;
    }
    const WallSum total = ordered_sum<WallSum>(n, [&](std::size_t i) {
      return WallSum{wc.force_x[i], wc.force_y[i], wc.force_z[i]};
    });
    wall.force = {total.x, total.y, total.z};
  }
}

void add_body_acceleration(ParticleStore& p, Vec3 g) {
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double m = 1.0 / p.inv_mass[i];
    p.fx[i] += m * g.x;
    p.fy[i] += m * g.y;
    p.fz[i] += m * g.z;
  }
}

}  // namespace agglo
