#include "agglo/engine/stepper.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/thread_share.hpp"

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
    add_wall_forces(particles_, walls_, wall_state, wall_candidates_, params_, spring_dt);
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

namespace {

// v += h F/m, w += h T/I for particle i: half a step's kick with h = dt/2. `Masses` gives the
// kicks' 1/m and 1/I: the particles' own, or the scaled ones of compress.mass_scaling (a loop of
// its own each, so that the real-mass loop is the one it always was).
struct OwnMasses {
  const ParticleStore& p;
  double inv_mass(std::size_t i) const { return p.inv_mass[i]; }
  double inv_inertia(std::size_t i) const { return p.inv_inertia[i]; }
};
struct ScaledMasses {
  const double* kick_inv_mass;
  const double* kick_inv_inertia;
  double inv_mass(std::size_t i) const { return kick_inv_mass[i]; }
  double inv_inertia(std::size_t i) const { return kick_inv_inertia[i]; }
};

template <class Masses>
inline void kick(ParticleStore& p, const Masses& m, std::size_t i, double h) {
  const double a = h * m.inv_mass(i), b = h * m.inv_inertia(i);
  p.vx[i] += a * p.fx[i];
  p.vy[i] += a * p.fy[i];
  p.vz[i] += a * p.fz[i];
  p.wx[i] += b * p.tx[i];
  p.wy[i] += b * p.ty[i];
  p.wz[i] += b * p.tz[i];
}

}  // namespace

void Simulation::half_kick() {
  if (mass_scale_.empty())
    half_kick_with(OwnMasses{particles_});
  else
    half_kick_with(ScaledMasses{kick_inv_mass_.data(), kick_inv_inertia_.data()});
}

template <class Masses>
void Simulation::half_kick_with(const Masses& masses) {
  ParticleStore& p = particles_;
  const double h = 0.5 * dt_;
  // The calling thread's share, as the force phase's per-particle loops (forces.hpp): no barrier.
  const IndexRange share = thread_share(p.size());
  for (std::size_t i = share.begin; i < share.end; ++i)
    kick(p, masses, i, h);
}

bool Simulation::kick_and_drift() {
  if (mass_scale_.empty()) return kick_and_drift_with(OwnMasses{particles_});
  return kick_and_drift_with(ScaledMasses{kick_inv_mass_.data(), kick_inv_inertia_.data()});
}

template <class Masses>
bool Simulation::kick_and_drift_with(const Masses& masses) {
  ParticleStore& p = particles_;
  const std::size_t n = p.size();
  const double h = 0.5 * dt_, dt = dt_;
  // The blow-up guard rides on the drift: a step longer than the skin, or a non-finite one, means
  // the run has diverged (a time step or stiffness out of range), and nothing after it is physics.
  // The pair list's rebuild test rides on it too: one pass over the particles, not three.
  const double limit2 = skin_ * skin_;
  const bool known = pairs_.has_reference(n);
  bool diverged = false, moved_too_far = !known;
#pragma omp parallel for schedule(static) reduction(|| : diverged, moved_too_far)
  for (std::size_t i = 0; i < n; ++i) {
    kick(p, masses, i, h);
    const double dx = dt * p.vx[i], dy = dt * p.vy[i], dz = dt * p.vz[i];
    p.x[i] += dx;
    p.y[i] += dy;
    p.z[i] += dz;
    diverged = diverged || !(dx * dx + dy * dy + dz * dz <= limit2);
    if (known) moved_too_far = moved_too_far || pairs_.moved_too_far(i, p.x[i], p.y[i], p.z[i]);
  }
  if (diverged) report_divergence();
  for (PlanarWall& w : walls_)
    w.point += dt * w.velocity;
  return moved_too_far;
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
