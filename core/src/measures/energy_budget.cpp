#include "agglo/measures/energy_budget.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "agglo/base/errors.hpp"
#include "agglo/base/gauss_legendre.hpp"
#include "agglo/base/reduce.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/io/binary.hpp"
#include "agglo/laws/bridge.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact.hpp"
#include "agglo/laws/contact_law.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/measures/measure.hpp"

namespace agglo {

namespace {

struct Sum5 {
  double a = 0, b = 0, c = 0, d = 0, e = 0;
  Sum5& operator+=(const Sum5& o) {
    a += o.a;
    b += o.b;
    c += o.c;
    d += o.d;
    e += o.e;
    return *this;
  }
};

// The half-step velocity and spin of particle i after a step: v - dt/2 F/m, w - dt/2 T/I (the
// forces saw these, velocity Verlet's kick-drift-kick).
struct HalfStep {
  Vec3 v, w;
};
HalfStep half_step(const ParticleStore& p, std::size_t i, double dt) {
  const double a = 0.5 * dt * p.inv_mass[i], b = 0.5 * dt * p.inv_inertia[i];
  return {Vec3{p.vx[i] - a * p.fx[i], p.vy[i] - a * p.fy[i], p.vz[i] - a * p.fz[i]},
          Vec3{p.wx[i] - b * p.tx[i], p.wy[i] - b * p.ty[i], p.wz[i] - b * p.tz[i]}};
}

template <class Normal, class Tangential>
StoredEnergy stored_of_laws(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  const PairState& s = sim.pair_state();
  const PairCoefficients& coeff = sim.pair_coefficients();
  const ContactParams& c = sim.params();
  StoredEnergy e;
  e.kinetic = kinetic_energy(p);
  const Sum5 pair_sum = ordered_sum<Sum5>(pairs.size(), [&](std::size_t q) -> Sum5 {
    const double h = f.gap[q];
    if (!(h < 0.0)) return {};
    const int i = pairs.first[q], j = pairs.second[q];
    const double r_star = effective_radius(p.radius[i], p.radius[j]);
    const double nc = Normal::per_pair ? coeff.normal_constant[q] : 0.0;
    const double tc = Tangential::per_pair ? coeff.tangential_constant[q] : 0.0;
    const ContactForceOfLaws law = contact_force<Normal, Tangential>(c, nc, tc, h);
    const Vec3 xi{s.spring_x[q], s.spring_y[q], s.spring_z[q]};
    return {Normal::energy_at_force(c, r_star, law.elastic, 1.0), 0.5 * law.stiffness * norm2(xi)};
  });
  e.elastic_normal = pair_sum.a;
  e.elastic_tangential = pair_sum.b;
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const PlanarWall& wall = sim.walls()[w];
    const WallContacts& wc = sim.wall_contacts()[w];
    const Sum5 wall_sum = ordered_sum<Sum5>(p.size(), [&](std::size_t i) -> Sum5 {
      const double r = p.radius[i];
      const double h = wall.gap(p.position(i), r);
      if (!(h < 0.0)) return {};
      const ContactForceOfLaws law = contact_force<Normal, Tangential>(
          c, Normal::constant(c, r), Tangential::constant(c, r), h);
      const Vec3 xi{wc.spring_x[i], wc.spring_y[i], wc.spring_z[i]};
      return {Normal::energy_at_force(c, r, law.elastic, 1.0), 0.5 * law.stiffness * norm2(xi)};
    });
    e.elastic_normal += wall_sum.a;
    e.elastic_tangential += wall_sum.b;
  }
  e.capillary = capillary_potential(sim);
  return e;
}

}  // namespace

StoredEnergy stored_energy(const Simulation& sim) {
  StoredEnergy e;
  const ContactParams& c = sim.params();
  with_contact_laws(c.normal_law, c.tangential_law,
                    [&]<class Normal, class Tangential>(Normal, Tangential) {
                      e = stored_of_laws<Normal, Tangential>(sim);
                    });
  return e;
}

double capillary_potential(const Simulation& sim) {
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  const PairState& s = sim.pair_state();
  const PairCoefficients& coeff = sim.pair_coefficients();
  const double theta = sim.params().contact_angle;
  double total = 0.0;
  with_bridge_law(sim.params().bridge_law, [&]<class Law>(Law) {
    total = ordered_sum<double>(pairs.size(), [&](std::size_t q) -> double {
      const double volume = s.bond_volume[q];
      if (!(volume > 0.0)) return 0.0;
      const BridgeConstants b{coeff.bridge_force[q], coeff.bridge_shape_a[q],
                              coeff.bridge_shape_b[q]};
      const double h = f.gap[q], h_max = rupture_distance(theta, volume);
      const double from = std::max(h, 0.0);
      if (from >= h_max) return 0.0;
      // |f_c| over the stretch to rupture; slightly inside h_max, where the law still holds.
      const double stretched = gauss_legendre(from, h_max, [&](double g) {
        return -bridge_force<Law>(b, std::min(g, std::nextafter(h_max, 0.0)), volume, theta);
      });
      const double pressed = h < 0.0 ? -b.contact_force * -h : 0.0;
      return -(stretched + pressed);
    });
  });
  return total;
}

void EnergyBudget::start(const Simulation& sim) {
  dissipated_ = {};
  started_ = true;
  remember(sim);
}

namespace {

// The tangential part of a contact force f on j (N): f less its normal part f_n n.
Vec3 tangential_part(Vec3 f, double normal, Vec3 n) {
  return f - normal * n;
}

}  // namespace

void EnergyBudget::remember(const Simulation& sim) {
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  const PairCoefficients& coeff = sim.pair_coefficients();
  const ParticleStore& p = sim.particles();
  const double dt = sim.dt();
  const std::size_t n = pairs.size();
  keys_.resize(n);
  gap_.resize(n);
  capillary_.resize(n);
  damping_.resize(n);
  tangential_x_.resize(n);
  tangential_y_.resize(n);
  tangential_z_.resize(n);
  const PairState& state = sim.pair_state();
  spring_x_.assign(state.spring_x.begin(), state.spring_x.begin() + static_cast<std::ptrdiff_t>(n));
  spring_y_.assign(state.spring_y.begin(), state.spring_y.begin() + static_cast<std::ptrdiff_t>(n));
  spring_z_.assign(state.spring_z.begin(), state.spring_z.begin() + static_cast<std::ptrdiff_t>(n));
  for (std::size_t q = 0; q < n; ++q) {
    keys_[q] = pairs.key(q);
    gap_[q] = f.gap[q];
    capillary_[q] = f.capillary(q);
    damping_[q] = tangential_x_[q] = tangential_y_[q] = tangential_z_[q] = 0.0;
    if (!(f.gap[q] < 0.0)) continue;
    const int i = pairs.first[q], j = pairs.second[q];
    const HalfStep a = half_step(p, i, dt), b = half_step(p, j, dt);
    const Vec3 nq{f.nx[q], f.ny[q], f.nz[q]};
    const Vec3 vc = (b.v - a.v) - cross(p.radius[j] * b.w + p.radius[i] * a.w, nq);
    damping_[q] = -coeff.gamma_n[q] * dot(vc, nq);
    const Vec3 t = tangential_part(f.force(q), f.normal(q), nq);
    tangential_x_[q] = t.x;
    tangential_y_[q] = t.y;
    tangential_z_[q] = t.z;
  }
  wall_.resize(sim.walls().size());
  const ContactParams& c = sim.params();
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const PlanarWall& wall = sim.walls()[w];
    const WallContacts& wc = sim.wall_contacts()[w];
    std::vector<double>& out = wall_[w];
    out.assign(7 * p.size(), 0.0);
    const Vec3 nw = -wall.normal;
    with_contact_laws(
        c.normal_law, c.tangential_law, [&]<class Normal, class Tangential>(Normal, Tangential) {
          for (std::size_t i = 0; i < p.size(); ++i) {
            const double r = p.radius[i];
            if (!(wall.gap(p.position(i), r) < 0.0)) continue;
            const HalfStep a = half_step(p, i, dt);
            const Vec3 vc = (wall.velocity - wall.frame_velocity) - a.v - cross(r * a.w, nw);
            const Dashpots g = contact_dashpots<Normal, Tangential>(c, r, 1.0 / p.inv_mass[i]);
            const Vec3 on_wall{wc.force_x[i], wc.force_y[i], wc.force_z[i]};
            const Vec3 t = tangential_part(on_wall, dot(on_wall, nw), nw);
            out[7 * i] = -g.normal * dot(vc, nw);
            out[7 * i + 1] = t.x;
            out[7 * i + 2] = t.y;
            out[7 * i + 3] = t.z;
            out[7 * i + 4] = wc.spring_x[i];
            out[7 * i + 5] = wc.spring_y[i];
            out[7 * i + 6] = wc.spring_z[i];
          }
        });
  }
}

namespace {

// The previous step's index of each pair of the list now (-1: new to the list), by a merge of
// the ascending keys.
std::vector<std::ptrdiff_t> previous_index(const std::vector<std::uint64_t>& old_keys,
                                           const PairList& pairs) {
  std::vector<std::ptrdiff_t> index(pairs.size(), -1);
  std::size_t o = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const std::uint64_t key = pairs.key(q);
    while (o < old_keys.size() && old_keys[o] < key)
      ++o;
    if (o < old_keys.size() && old_keys[o] == key) index[q] = static_cast<std::ptrdiff_t>(o);
  }
  return index;
}

struct Previous {
  const std::vector<double>&gap, &capillary, &damping, &tx, &ty, &tz, &sx, &sy, &sz;
  const std::vector<std::vector<double>>& wall;
};

template <class Normal, class Tangential>
DissipatedEnergy step_work(const Simulation& sim, const std::vector<std::ptrdiff_t>& before,
                           const Previous& old) {
  const ParticleStore& p = sim.particles();
  const PairList& pairs = sim.pairs();
  const PairForces& f = sim.pair_forces();
  const PairState& s = sim.pair_state();
  const PairCoefficients& coeff = sim.pair_coefficients();
  const ContactParams& c = sim.params();
  const double dt = sim.dt();
  const bool lubricated = !coeff.lubrication.empty();
  const Sum5 pairs_sum = ordered_sum<Sum5>(pairs.size(), [&](std::size_t q) -> Sum5 {
    Sum5 out;
    const std::ptrdiff_t o = before[q];
    const double h = f.gap[q];
    const double fc = f.capillary(q), fc_old = o >= 0 ? old.capillary[o] : 0.0;
    // A pair new to the list held no bond before (the list covers every bond's reach).
    const double h_old = o >= 0 ? old.gap[o] : h;
    if (fc != 0.0 || fc_old != 0.0) out.e = -0.5 * (fc + fc_old) * (h - h_old);
    const bool touching = h < 0.0;
    const bool touched = o >= 0 && old.gap[o] < 0.0;
    const bool bonded = lubricated && s.bond_volume[q] > 0.0;
    if (!touching && !touched && !bonded) return out;
    const int i = pairs.first[q], j = pairs.second[q];
    const HalfStep a = half_step(p, i, dt), b = half_step(p, j, dt);
    const Vec3 n{f.nx[q], f.ny[q], f.nz[q]};
    const Vec3 vc = (b.v - a.v) - cross(p.radius[j] * b.w + p.radius[i] * a.w, n);
    const double vn = dot(vc, n);
    const Vec3 vt = vc - vn * n;
    if (bonded) {
      const double floor = coeff.lubrication_gap[q];
      out.d = coeff.lubrication[q] * vn * vn / std::max(h, floor) * dt;
    }
    const double fd = touching ? -coeff.gamma_n[q] * vn : 0.0;
    const Vec3 ft = touching ? tangential_part(f.force(q), f.normal(q), n) : Vec3{};
    const double fd_old = touched ? old.damping[o] : 0.0;
    const Vec3 ft_old = touched ? Vec3{old.tx[o], old.ty[o], old.tz[o]} : Vec3{};
    // The work of this step's forces and the last step's on the step's motion, half each.
    out.a = -0.5 * (fd + fd_old) * vn * dt;
    // The tangential work less what the spring took up: the dashpot's while the contact sticks,
    // Coulomb's while it slides.
    const Vec3 spring{s.spring_x[q], s.spring_y[q], s.spring_z[q]};
    const Vec3 spring_old = touched ? Vec3{old.sx[o], old.sy[o], old.sz[o]} : Vec3{};
    const double nc = Normal::per_pair ? coeff.normal_constant[q] : 0.0;
    const double tc = Tangential::per_pair ? coeff.tangential_constant[q] : 0.0;
    const double kt = touching  ? contact_force<Normal, Tangential>(c, nc, tc, h).stiffness
                      : touched ? contact_force<Normal, Tangential>(c, nc, tc, old.gap[o]).stiffness
                                : 0.0;
    const double lost =
        -0.5 * dot(ft + ft_old, vt) * dt - 0.5 * kt * (norm2(spring) - norm2(spring_old));
    if (touching && f.sliding[q])
      out.c = lost;
    else
      out.b = lost;
    return out;
  });
  DissipatedEnergy d;
  d.normal = pairs_sum.a;
  d.tangential = pairs_sum.b;
  d.sliding = pairs_sum.c;
  d.viscous = pairs_sum.d;
  d.capillary = pairs_sum.e;
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    const PlanarWall& wall = sim.walls()[w];
    const WallContacts& wc = sim.wall_contacts()[w];
    const std::vector<double>& prior = old.wall[w];
    const Vec3 nw = -wall.normal;
    const Sum5 wall_sum = ordered_sum<Sum5>(p.size(), [&](std::size_t i) -> Sum5 {
      const double r = p.radius[i];
      const bool touching = wall.gap(p.position(i), r) < 0.0;
      const double fd_old = prior[7 * i];
      const Vec3 ft_old{prior[7 * i + 1], prior[7 * i + 2], prior[7 * i + 3]};
      const Vec3 spring_old{prior[7 * i + 4], prior[7 * i + 5], prior[7 * i + 6]};
      if (!touching && fd_old == 0.0 && norm2(ft_old) == 0.0 && norm2(spring_old) == 0.0) return {};
      const HalfStep a = half_step(p, i, dt);
      const Vec3 vc = (wall.velocity - wall.frame_velocity) - a.v - cross(r * a.w, nw);
      const double vn = dot(vc, nw);
      const Vec3 vt = vc - vn * nw;
      double fd = 0.0, kt = 0.0;
      Vec3 ft;
      bool slides = false;
      Sum5 out;
      const double h = wall.gap(p.position(i), r);
      if (touching) {
        const Dashpots g = contact_dashpots<Normal, Tangential>(c, r, 1.0 / p.inv_mass[i]);
        const Vec3 on_wall{wc.force_x[i], wc.force_y[i], wc.force_z[i]};
        fd = -g.normal * vn;
        const double pressing = dot(on_wall, nw);
        ft = tangential_part(on_wall, pressing, nw);
        kt = contact_force<Normal, Tangential>(c, Normal::constant(c, r),
                                               Tangential::constant(c, r), h)
                 .stiffness;
        // The wall keeps no sliding flag: at Coulomb's limit, to rounding.
        slides =
            norm(ft) >= (1.0 - 1e-9) * wall.friction * std::max(0.0, pressing) && norm(ft) > 0.0;
      }
      out.a = -0.5 * (fd + fd_old) * vn * dt;
      const Vec3 spring{wc.spring_x[i], wc.spring_y[i], wc.spring_z[i]};
      if (!touching)
        kt = contact_force<Normal, Tangential>(c, Normal::constant(c, r),
                                               Tangential::constant(c, r), -1e-3 * r)
                 .stiffness;
      const double lost =
          -0.5 * dot(ft + ft_old, vt) * dt - 0.5 * kt * (norm2(spring) - norm2(spring_old));
      if (slides)
        out.c = lost;
      else
        out.b = lost;
      return out;
    });
    d.normal += wall_sum.a;
    d.tangential += wall_sum.b;
    d.sliding += wall_sum.c;
  }
  return d;
}

}  // namespace

void EnergyBudget::after_step(const Simulation& sim) {
  if (!started_) throw std::logic_error("EnergyBudget::after_step before start()");
  std::vector<std::ptrdiff_t> before;
  const PairList& pairs = sim.pairs();
  bool same = keys_.size() == pairs.size();
  for (std::size_t q = 0; same && q < pairs.size(); ++q)
    same = keys_[q] == pairs.key(q);
  if (same) {
    before.resize(pairs.size());
    for (std::size_t q = 0; q < pairs.size(); ++q)
      before[q] = static_cast<std::ptrdiff_t>(q);
  } else {
    before = previous_index(keys_, pairs);
  }
  const ContactParams& c = sim.params();
  const Previous old{gap_,          capillary_, damping_,  tangential_x_, tangential_y_,
                     tangential_z_, spring_x_,  spring_y_, spring_z_,     wall_};
  DissipatedEnergy step;
  with_contact_laws(c.normal_law, c.tangential_law,
                    [&]<class Normal, class Tangential>(Normal, Tangential) {
                      step = step_work<Normal, Tangential>(sim, before, old);
                    });
  dissipated_.normal += step.normal;
  dissipated_.tangential += step.tangential;
  dissipated_.sliding += step.sliding;
  dissipated_.viscous += step.viscous;
  dissipated_.capillary += step.capillary;
  remember(sim);
}

void EnergyBudget::save(io::BinaryWriter& out) const {
  out.put<std::uint8_t>(started_ ? 1 : 0);
  for (double v : {dissipated_.normal, dissipated_.tangential, dissipated_.sliding,
                   dissipated_.viscous, dissipated_.capillary})
    out.put(v);
  out.put_vector(keys_);
  for (const std::vector<double>* v :
       {&gap_, &capillary_, &damping_, &tangential_x_, &tangential_y_, &tangential_z_, &spring_x_,
        &spring_y_, &spring_z_})
    out.put_vector(*v);
  out.put<std::uint64_t>(wall_.size());
  for (const std::vector<double>& w : wall_)
    out.put_vector(w);
}

void EnergyBudget::load(io::BinaryReader& in) {
  started_ = in.get<std::uint8_t>() != 0;
  for (double* v : {&dissipated_.normal, &dissipated_.tangential, &dissipated_.sliding,
                    &dissipated_.viscous, &dissipated_.capillary})
    *v = in.get<double>();
  in.get_vector(keys_);
  for (std::vector<double>* v : {&gap_, &capillary_, &damping_, &tangential_x_, &tangential_y_,
                                 &tangential_z_, &spring_x_, &spring_y_, &spring_z_})
    in.get_vector(*v);
  const auto walls = in.get<std::uint64_t>();
  if (walls > 64) throw InputError(in.origin() + ": damaged (energy budget)");
  wall_.resize(walls);
  for (std::vector<double>& w : wall_)
    in.get_vector(w);
  for (const std::vector<double>* v :
       {&gap_, &capillary_, &damping_, &tangential_x_, &tangential_y_, &tangential_z_, &spring_x_,
        &spring_y_, &spring_z_})
    if (v->size() != keys_.size()) throw InputError(in.origin() + ": damaged (energy budget)");
}

}  // namespace agglo
