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
#pragma omp parallel for schedule(static)
  for (std::size_t q = 0; q < np; ++q) {
    const int i = pairs.first[q], j = pairs.second[q];
    const double ri = p.radius[i], rj = p.radius[j];
    const Vec3 d{p.x[j] - p.x[i], p.y[j] - p.y[i], p.z[j] - p.z[i]};
    const double dist = norm(d);
    const Vec3 n = (1.0 / dist) * d;
    const double h = dist - ri - rj;

    // Velocity of j relative to i at the contact point (SPEC §1).
    const Vec3 wi{p.wx[i], p.wy[i], p.wz[i]}, wj{p.wx[j], p.wy[j], p.wz[j]};
    const Vec3 vc =
        Vec3{p.vx[j] - p.vx[i], p.vy[j] - p.vy[i], p.vz[j] - p.vz[i]} - cross(rj * wj + ri * wi, n);
    const double vn = dot(vc, n);
    const Vec3 vt = vc - vn * n;

    const double m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
    const double gn = pair_damping(c.damping, c.gamma_n, c.damping_ratio, c.k_n, m_eff);
    const double gt = pair_damping(c.damping, c.gamma_t, c.damping_ratio, c.k_n, m_eff);
    const double fe = normal_elastic(c.k_n, h);
    const double fd = normal_damping(gn, vn, h);

    double fc = 0.0;
    const double vb = state.bond_volume[q];
    if (vb > 0.0)
      fc = capillary_force_of_bond(c.kappa, ri, rj, h, vb, c.contact_angle, c.lambda_prefactor);

    Vec3 ft{}, spring{};
    bool sliding = false;
    if (h < 0.0) {
      const Vec3 old{state.spring_x[q], state.spring_y[q], state.spring_z[q]};
      spring = spring_onto_tangent_plane(old, n) + spring_dt * vt;
      const TangentialForce t = tangential_force(c.k_t, gt, c.friction, fe + fd, spring, vt);
      ft = t.force;
      spring = t.spring;
      sliding = t.sliding;
    }
    state.spring_x[q] = spring.x;
    state.spring_y[q] = spring.y;
    state.spring_z[q] = spring.z;

    const double fn = fe + fd + fc;
    const Vec3 f = fn * n + ft;
    const Vec3 nxft = cross(n, ft);
    out.fx[q] = f.x;
    out.fy[q] = f.y;
    out.fz[q] = f.z;
    out.nx[q] = n.x;
    out.ny[q] = n.y;
    out.nz[q] = n.z;
    out.tx[q] = nxft.x;
    out.ty[q] = nxft.y;
    out.tz[q] = nxft.z;
    out.normal[q] = fn;
    out.capillary[q] = fc;
    out.gap[q] = h;
    out.sliding[q] = sliding ? 1 : 0;
  }
}

void gather_pair_forces(ParticleStore& p, const PairList& pairs, const PairForces& f) {
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double sfx = 0, sfy = 0, sfz = 0, stx = 0, sty = 0, stz = 0;
    for (int e = pairs.gather_start[i]; e < pairs.gather_start[i + 1]; ++e) {
      const int q = pairs.gather_pair[e];
      // The pair's force acts on its second particle; its first particle takes the opposite.
      const double sign = pairs.gather_side[e] ? 1.0 : -1.0;
      sfx += sign * f.fx[q];
      sfy += sign * f.fy[q];
      sfz += sign * f.fz[q];
      stx += f.tx[q];
      sty += f.ty[q];
      stz += f.tz[q];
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
        wc.spring_x[i] = wc.spring_y[i] = wc.spring_z[i] = 0.0;
        wc.force_x[i] = wc.force_y[i] = wc.force_z[i] = 0.0;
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
