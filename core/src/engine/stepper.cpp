#include "agglo/engine/stepper.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/thread_share.hpp"
#include "agglo/base/vector_clones.hpp"

namespace agglo {

Simulation::Simulation(ParticleStore particles, ContactParams params, double dt, double skin)
    : particles_(std::move(particles)), params_(params), dt_(dt), skin_(skin) {
  if (!(dt > 0.0)) throw InputError("Simulation: the time step must be > 0");
  if (!(skin > 0.0)) throw InputError("Simulation: the pair-list skin must be > 0");
  pairs_.build(particles_, range_, skin_);
  state_.reset(pairs_.size());
  prime_forces();
}

double Simulation::default_skin(const ParticleStore& particles) {
  return 0.2 * particles.min_radius();
}

std::size_t Simulation::add_wall(PlanarWall wall) {
  if (steps_ != 0) throw std::logic_error("Simulation::add_wall after the first step");
  walls_.push_back(std::move(wall));
  wall_contacts_.emplace_back();
  wall_contacts_.back().resize(particles_.size());
  prime_forces();
  return walls_.size() - 1;
}

void Simulation::set_mass_scale(std::vector<double> scale) {
  if (steps_ != 0) throw std::logic_error("Simulation::set_mass_scale after the first step");
  const std::size_t n = particles_.size();
  if (!scale.empty() && scale.size() != n)
    throw std::invalid_argument("Simulation::set_mass_scale: one factor per particle");
  for (double s : scale)
    if (!(s >= 1.0) || !std::isfinite(s))
      throw std::invalid_argument("Simulation::set_mass_scale: factors must be finite and >= 1");
  mass_scale_ = std::move(scale);
  kick_inv_mass_.clear();
  kick_inv_inertia_.clear();
  if (mass_scale_.empty()) return;
  kick_inv_mass_.resize(n);
  kick_inv_inertia_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    kick_inv_mass_[i] = particles_.inv_mass[i] / mass_scale_[i];
    kick_inv_inertia_[i] = particles_.inv_inertia[i] / mass_scale_[i];
  }
}

void Simulation::set_interaction_range(double range) {
  range_ = range;
  rebuild_pairs();
  refresh_pair_forces();
}

void Simulation::rebuild_pairs() {
  const std::vector<std::uint64_t> old_keys = pair_keys(pairs_);
  pairs_.build(particles_, range_, skin_);
  const PairState::CarryReport report = state_.carry_over(old_keys, pairs_);
  lost_bonds_ += report.lost_bonds;
  // Cannot happen while the range covers every bond's h_max; if it ever does, the liquid stays
  // on the two particles as films rather than vanishing (the audit stays exact).
  if (liquid_ && !report.lost.empty()) liquid_->keep_as_films(particles_, report.lost);
}

void Simulation::evaluate_pair_forces(PairState& state, double spring_dt) {
  pair_coefficients_.update(particles_, pairs_, params_);
  pair_forces_.resize(pairs_.size(), particles_.size());
#pragma omp parallel
  {
    compute_pair_forces(particles_, pairs_, pair_coefficients_, state, params_, spring_dt,
                        pair_forces_);
  }
}

void Simulation::evaluate_forces(PairState& state, std::vector<WallContacts>& wall_state,
                                 double spring_dt, bool then_kick) {
  pair_coefficients_.update(particles_, pairs_, params_);
  pair_forces_.resize(pairs_.size(), particles_.size());
  update_wall_candidates(particles_, pairs_, walls_, wall_state, wall_candidates_);
  const bool gravity = norm2(gravity_) > 0.0;
  // One parallel region for the whole force phase, with one barrier inside: after the pair
  // kernel, whose forces the gather reads across the threads' shares. The per-particle phases
  // after it run on each thread's own share with no barrier between them (forces.hpp).
#pragma omp parallel
  {
    compute_pair_forces(particles_, pairs_, pair_coefficients_, state, params_, spring_dt,
                        pair_forces_);
    gather_pair_forces(particles_, pairs_, pair_forces_);
    add_wall_forces(particles_, pair_forces_, walls_, wall_state, wall_candidates_, params_,
                    spring_dt);
    if (gravity) add_body_acceleration(particles_, gravity_);
    if (then_kick) half_kick();
  }
  sum_wall_forces(walls_, wall_state, wall_candidates_);
}

void Simulation::set_gravity(Vec3 gravity) {
  gravity_ = gravity;
  prime_forces();
}

void Simulation::prime_forces() {
  // The contact state (springs) must not change: evaluate on copies, keep only the forces. The
  // walls' candidate lists are made on the real state first: a particle a wall moved by hand has
  // left out of reach has no contact, so its spring goes, as the next step would clear it.
  update_wall_candidates(particles_, pairs_, walls_, wall_contacts_, wall_candidates_);
  PairState springs = state_;
  std::vector<WallContacts> wall_springs = wall_contacts_;
  evaluate_forces(springs, wall_springs, 0.0, false);
  for (std::size_t w = 0; w < wall_contacts_.size(); ++w) {
    wall_contacts_[w].force_x = std::move(wall_springs[w].force_x);
    wall_contacts_[w].force_y = std::move(wall_springs[w].force_y);
    wall_contacts_[w].force_z = std::move(wall_springs[w].force_z);
  }
}

void Simulation::refresh_pair_forces() {
  PairState springs = state_;
  evaluate_pair_forces(springs, 0.0);
}

// The kicks' 1/m and 1/I: the particles' own, or the scaled ones of compress.mass_scaling.
struct KickMasses {
  const double* inv_mass;
  const double* inv_inertia;
};

namespace {

// v += h F/m, w += h T/I for particles [begin, end): half a step's kick with h = dt/2. A function
// of its own with restrict arrays, so that it vectorises (inside an OpenMP region GCC reloads
// the arrays through the region's shared data and does not).
AGGLO_VECTOR_CLONES void kick_range(std::size_t begin, std::size_t end,
                                    const double* __restrict inv_mass,
                                    const double* __restrict inv_inertia,
                                    const double* __restrict fx, const double* __restrict fy,
                                    const double* __restrict fz, const double* __restrict tx,
                                    const double* __restrict ty, const double* __restrict tz,
                                    double* __restrict vx, double* __restrict vy,
                                    double* __restrict vz, double* __restrict wx,
                                    double* __restrict wy, double* __restrict wz, double h) {
  for (std::size_t i = begin; i < end; ++i) {
    const double a = h * inv_mass[i], b = h * inv_inertia[i];
    vx[i] += a * fx[i];
    vy[i] += a * fy[i];
    vz[i] += a * fz[i];
    wx[i] += b * tx[i];
    wy[i] += b * ty[i];
    wz[i] += b * tz[i];
  }
}

// What the drift found: steps longer than the skin or not finite, and particles that moved more
// than half a skin from where the pair list saw them (counts, so that the tests vectorise).
struct DriftCounts {
  std::int64_t diverged = 0, moved_too_far = 0;
};

// The drift x += dt v of particles [begin, end) after their first kick, with the blow-up guard
// and the pair list's rebuild test (PairList::moved_too_far(), term for term) on the new
// positions; `ref_x` null: no list positions to test against.
AGGLO_VECTOR_CLONES DriftCounts drift_range(
    std::size_t begin, std::size_t end, const double* __restrict vx, const double* __restrict vy,
    const double* __restrict vz, double* __restrict x, double* __restrict y, double* __restrict z,
    const double* __restrict ref_x, const double* __restrict ref_y, const double* __restrict ref_z,
    double dt, double limit2, double reference_limit2) {
  std::int64_t diverged = 0, moved = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double dx = dt * vx[i], dy = dt * vy[i], dz = dt * vz[i];
    x[i] += dx;
    y[i] += dy;
    z[i] += dz;
    diverged += !(dx * dx + dy * dy + dz * dz <= limit2);
  }
  if (ref_x != nullptr) {
    for (std::size_t i = begin; i < end; ++i) {
      const double rx = x[i] - ref_x[i], ry = y[i] - ref_y[i], rz = z[i] - ref_z[i];
      moved += !(rx * rx + ry * ry + rz * rz <= reference_limit2);
    }
  }
  return {diverged, moved};
}

void kick_share(ParticleStore& p, KickMasses m, double h) {
  const IndexRange share = thread_share(p.size());
  kick_range(share.begin, share.end, m.inv_mass, m.inv_inertia, p.fx.data(), p.fy.data(),
             p.fz.data(), p.tx.data(), p.ty.data(), p.tz.data(), p.vx.data(), p.vy.data(),
             p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data(), h);
}

}  // namespace

KickMasses Simulation::kick_masses() const {
  if (mass_scale_.empty()) return {particles_.inv_mass.data(), particles_.inv_inertia.data()};
  return {kick_inv_mass_.data(), kick_inv_inertia_.data()};
}

void Simulation::half_kick() {
  // The calling thread's share, as the force phase's per-particle loops (forces.hpp): no barrier.
  kick_share(particles_, kick_masses(), 0.5 * dt_);
}

bool Simulation::kick_and_drift() {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double h = 0.5 * dt_, dt = dt_;
  // The blow-up guard rides on the drift: a step longer than the skin, or a non-finite one, means
  // the run has diverged (a time step or stiffness out of range), and nothing after it is physics.
  // The pair list's rebuild test rides on it too: one pass over the particles, not three.
  const double limit2 = skin_ * skin_;
  const bool known = pairs_.has_reference(n);
  const KickMasses masses = kick_masses();
  std::int64_t diverged = 0, moved = 0;
#pragma omp parallel reduction(+ : diverged, moved)
  {
    kick_share(p, masses, h);
    const IndexRange share = thread_share(n);
    const DriftCounts counts = drift_range(
        share.begin, share.end, p.vx.data(), p.vy.data(), p.vz.data(), p.x.data(), p.y.data(),
        p.z.data(), known ? pairs_.reference_x().data() : nullptr,
        known ? pairs_.reference_y().data() : nullptr,
        known ? pairs_.reference_z().data() : nullptr, dt, limit2, pairs_.rebuild_distance2());
    diverged += counts.diverged;
    moved += counts.moved_too_far;
  }
  if (diverged != 0) report_divergence();
  for (PlanarWall& w : walls_)
    w.point += dt * w.velocity;
  return !known || moved != 0;
}

void Simulation::report_divergence() const {
  const ParticleStore& p = particles_;
  std::size_t worst = 0;
  double worst2 = -1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v2 = norm2(p.velocity(i)) + norm2(p.force(i));
    if (!std::isfinite(v2)) {
      worst = i;
      break;
    }
    if (norm2(p.velocity(i)) > worst2) {
      worst2 = norm2(p.velocity(i));
      worst = i;
    }
  }
  const double moved = dt_ * norm(p.velocity(worst));
  throw DivergenceError(
      fmt::format(
          "the run diverged at step {}: particle {} (radius {:.3g} m) {} in one step "
          "(velocity {}, force {}). Likely cause: the time step is too large for the "
          "stiffness or damping (run.dt, contact.k_n or contact.youngs_modulus, contact.gamma_n; "
          "try run.dt = "
          "\"auto\"), or a stiffness or force out of range",
          steps_ + 1, p.id[worst], p.radius[worst],
          std::isfinite(moved)
              ? fmt::format("moved {:.3g} m, more than the skin {:.3g} m", moved, skin_)
              : std::string("has a non-finite position"),
          fmt::format("({:.3g}, {:.3g}, {:.3g}) m/s", p.vx[worst], p.vy[worst], p.vz[worst]),
          fmt::format("({:.3g}, {:.3g}, {:.3g}) N", p.fx[worst], p.fy[worst], p.fz[worst])),
      worst);
}

void Simulation::step() {
  if (kick_and_drift()) rebuild_pairs();
  // Dry, the second half kick runs in the force phase's parallel region. Wet, it waits for the
  // liquid update: a widening of the pair list there re-evaluates the per-pair forces that
  // observers read, which must see the half-step velocities the step's forces saw.
  evaluate_forces(state_, wall_contacts_, dt_, !liquid_);
  if (liquid_) {
    update_liquid();
#pragma omp parallel
    half_kick();
  }
  ++steps_;
  time_ = static_cast<double>(steps_) * dt_;
}

void Simulation::activate_liquid(const LiquidParams& params) {
  liquid_ = std::make_unique<LiquidBonds>(params);
  run_liquid(&LiquidBonds::activate);
  prime_forces();
}

void Simulation::update_liquid() {
  run_liquid(&LiquidBonds::after_forces);
#ifndef NDEBUG
  // After the widenings the update asked for (a rebuild may put liquid on particles as films).
  if (liquid_->audit(*this) > 1e-10)
    throw RunError(fmt::format("liquid audit failed at step {}: relative error {:.3g}", steps_ + 1,
                               liquid_->audit(*this)));
#endif
}

void Simulation::run_liquid(RangeRequest (LiquidBonds::*update)(Simulation&)) {
  // Each round widens the list to what the bonds need (then once more to the exact N's range):
  // two or three rounds; many more would mean the rule and the list no longer agree.
  constexpr int kMaxRounds = 64;
  for (int round = 0; round < kMaxRounds; ++round) {
    const RangeRequest request = (liquid_.get()->*update)(*this);
    if (request.range > 0.0) set_interaction_range(request.range);
    if (!request.decide_again) return;
  }
  throw RunError(
      fmt::format("the liquid update at step {} asked for a wider pair list {} times "
                  "over (range now {:.3g} m)",
                  steps_ + 1, kMaxRounds, range_));
}

double liquid_volume(const ParticleStore& p, double volume_ratio) {
  double solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    solid += sphere_mass(p.radius[i], 1.0);
  return volume_ratio * solid;
}

void Simulation::run(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s)
    step();
}

}  // namespace agglo
