#include "agglo/experiments/impact.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "agglo/base/errors.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/io/binary.hpp"
#include "agglo/measures/measure.hpp"

namespace agglo {

namespace {

constexpr std::uint32_t kProtocolTag = 0x41494d31;  // "AIM1"
// The internal kinetic energy below which the fragments count as at rest, over the incident one.
constexpr double kRestFraction = 1e-4;

double lowest_surface(const ParticleStore& p) {
  double z = INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    z = std::min(z, p.z[i] - p.radius[i]);
  return z;
}

// Each fragment's kinetic energy less that of its rigid motion (the centre of mass's translation
// and the rotation that carries its angular momentum about it), summed over the fragments (J).
double internal_kinetic_energy(const ParticleStore& p, const Fragments& fragments) {
  const std::size_t count = fragments.count();
  std::vector<Eigen::Vector3d> com(count, Eigen::Vector3d::Zero()),
      momentum(count, Eigen::Vector3d::Zero());
  std::vector<double> energy(count, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto f = static_cast<std::size_t>(fragments.of[i]);
    const double m = 1.0 / p.inv_mass[i];
    com[f] += m * Eigen::Vector3d(p.x[i], p.y[i], p.z[i]);
    momentum[f] += m * Eigen::Vector3d(p.vx[i], p.vy[i], p.vz[i]);
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double w2 = p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
    energy[f] += 0.5 * (m * v2 + w2 / p.inv_inertia[i]);
  }
  std::vector<Eigen::Matrix3d> inertia(count, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> spin(count, Eigen::Vector3d::Zero());
  for (std::size_t f = 0; f < count; ++f)
    com[f] /= fragments.mass[f];
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto f = static_cast<std::size_t>(fragments.of[i]);
    const double m = 1.0 / p.inv_mass[i], moment = 1.0 / p.inv_inertia[i];
    const Eigen::Vector3d r = Eigen::Vector3d(p.x[i], p.y[i], p.z[i]) - com[f];
    const Eigen::Vector3d v =
        Eigen::Vector3d(p.vx[i], p.vy[i], p.vz[i]) - momentum[f] / fragments.mass[f];
    inertia[f] += m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()) +
                  moment * Eigen::Matrix3d::Identity();
    spin[f] += m * r.cross(v) + moment * Eigen::Vector3d(p.wx[i], p.wy[i], p.wz[i]);
  }
  double total = 0.0;
  for (std::size_t f = 0; f < count; ++f) {
    const double translation = 0.5 * momentum[f].squaredNorm() / fragments.mass[f];
    const double rotation = 0.5 * spin[f].dot(inertia[f].ldlt().solve(spin[f]));
    total += std::max(0.0, energy[f] - translation - rotation);
  }
  return total;
}

}  // namespace

std::string impact_series_header() {
  return "step,time,kinetic_energy,wall_force_normal,wall_force_tangential,bonds,"
         "bonds_broken_total,contacts,fragments,largest_fragment_mass_fraction,"
         "captured_mass_fraction,expansion,internal_kinetic_energy,energy_dissipated,"
         "energy_balance_error";
}

std::string impact_series_line(const ImpactRow& r) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", r.step, r.time,
                     r.kinetic_energy, r.wall_force_normal, r.wall_force_tangential, r.bonds,
                     r.bonds_broken_total, r.contacts, r.fragments,
                     r.largest_fragment_mass_fraction, r.captured_mass_fraction, r.expansion,
                     r.internal_kinetic_energy, r.energy_dissipated, r.energy_balance_error);
}

ImpactTest::ImpactTest(const Config& config, ParticleStore granule) : config_(config) {
  if (config.impact.wet_wall)
    throw InputError(
        "impact.wet_wall = true: liquid bridges to the wall are not supported yet (the wall is "
        "dry, docs/model.md#impact-test); set it to false");
  if (granule.size() < 1) throw InputError("the granule holds no particle");
  for (std::size_t i = 0; i < granule.size(); ++i) {
    granule.set_velocity(i, {});
    granule.set_angular_velocity(i, {});
  }
  granule.permute(cell_order(granule, 2.0 * granule.max_radius()));

  const ContactParams contact = ContactParams::from(config);
  const double wall_friction = config.impact.wall_friction.value_or(contact.friction);
  const SizeClasses sizes{granule.min_radius(), granule.max_radius(), config.particles.density,
                          wall_friction};
  limits_ = choose_time_step(contact, sizes, config.run.dt, config.run.dt_max,
                             config.run.spring_safety, false);
  double sum_r = 0;
  for (double r : granule.radius)
    sum_r += r;
  mean_radius_ = sum_r / static_cast<double>(granule.size());
  const double solid = agglo::liquid_volume(granule, 1.0);
  const double gap = config.impact.gap.value_or(0.5 * config.particles.d_max);
  const double z_wall = lowest_surface(granule) - gap;

  const double skin = Simulation::default_skin(granule);
  sim_ = std::make_unique<Simulation>(std::move(granule), contact, limits_.dt, skin);
  PlanarWall target;
  target.name = "target";
  target.point = {0, 0, z_wall};
  target.normal = {0, 0, 1};
  target.friction = wall_friction;
  wall_ = sim_->add_wall(target);
  wetting_ = wet_granule(*sim_, config, solid);
  relax_energy_ = rest_energy_per_particle(contact, mean_radius_);
  relax_steps_max_ = static_cast<std::uint64_t>(std::ceil(config.compress.relax_time / limits_.dt));
}

bool ImpactTest::advance(std::uint64_t steps) {
  Simulation& sim = *sim_;
  std::uint64_t left = steps;
  while (left > 0 && phase_ != Phase::done) {
    if (phase_ == Phase::relax) {
      if (sim.steps_done() >= relax_steps_max_) {
        launch();
        return false;
      }
      sim.step();
      --left;
      if (sim.steps_done() % kRelaxCheckEvery == 0) {
        const double per_particle =
            kinetic_energy(sim.particles()) / static_cast<double>(sim.particles().size());
        if (per_particle < relax_energy_) {
          relaxed_ = true;
          launch();
          return false;
        }
      }
      continue;
    }
    sim.step();
    budget_.after_step(sim);
    --left;
    const std::uint64_t done = sim.steps_done() - launch_step_;
    if (done % static_cast<std::uint64_t>(config_.impact.output_every) == 0) record_row();
    if (end_ == End::running && time_since_launch() >= duration_) {
      if (series_.empty() || series_.back().step != sim.steps_done()) record_row();
      if (end_ == End::running) end_ = End::duration_max;
    }
    if (end_ != End::running) phase_ = Phase::done;
  }
  return phase_ == Phase::done;
}

void ImpactTest::launch() {
  Simulation& sim = *sim_;
  ParticleStore& p = sim.particles();
  const double gap = config_.impact.gap.value_or(0.5 * config_.particles.d_max);
  sim.walls()[wall_].point = {0, 0, lowest_surface(p) - gap};
  diameter_ = granule_height(p);
  const GranuleMeasures g = granule_measures(p);
  centre_x_ = g.centre.x;
  centre_y_ = g.centre.y;
  const double v = config_.impact.velocity;
  const double angle = config_.impact.angle * std::numbers::pi / 180.0;
  const Vec3 launch_velocity{v * std::sin(angle), 0.0, -v * std::cos(angle)};
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.set_velocity(i, launch_velocity);
    p.set_angular_velocity(i, {});
  }
  // The forces of the launched state (its dashpots see no relative motion) and the wall's
  // candidates where it now is.
  sim.prime_forces();
  const double time_scale = diameter_ / v;
  duration_ = config_.impact.duration_max.value_or(kImpactDurationMax * time_scale);
  quiet_time_ = config_.impact.quiet_time.value_or(kImpactQuietTime * time_scale);
  launch_step_ = sim.steps_done();
  initial_bonds_ = bond_keys();
  if (const LiquidBonds* l = sim.liquid()) {
    const LiquidCounters c = l->counters(sim);
    broken_at_launch_ = c.broken;
    events_seen_ = c.formed + c.broken;
  }
  at_launch_ = stored_energy(sim);
  incident_energy_ = at_launch_.kinetic;
  budget_.start(sim);
  quiet_since_ = 0.0;
  phase_ = Phase::impact;
  record_row();
}

double ImpactTest::time_since_launch() const {
  if (phase_ == Phase::relax) return 0.0;
  return static_cast<double>(sim_->steps_done() - launch_step_) * sim_->dt();
}

double ImpactTest::progress() const {
  return duration_ > 0.0 ? std::min(1.0, time_since_launch() / duration_) : 0.0;
}

std::vector<std::uint64_t> ImpactTest::bond_keys() const {
  std::vector<std::uint64_t> keys;
  const PairList& pairs = sim_->pairs();
  const PairState& s = sim_->pair_state();
  for (std::size_t q = 0; q < pairs.size(); ++q)
    if (s.bond_volume[q] > 0.0) keys.push_back(pairs.key(q));
  return keys;
}

std::vector<std::uint8_t> ImpactTest::captured() const {
  const ParticleStore& p = sim_->particles();
  const PlanarWall& wall = sim_->walls()[wall_];
  std::vector<std::uint8_t> out(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    out[i] = wall.gap(p.position(i), p.radius[i]) < 0.0 ? 1 : 0;
  return out;
}

Fragments ImpactTest::fragments() const {
  return find_fragments(sim_->particles(), sim_->pairs(), sim_->pair_state(), sim_->pair_forces());
}

double ImpactTest::balance_error() const {
  if (!(incident_energy_ > 0.0)) return 0.0;
  const StoredEnergy now = stored_energy(*sim_);
  const DissipatedEnergy& d = budget_.dissipated();
  const double before = at_launch_.kinetic + at_launch_.elastic();
  const double after = now.kinetic + now.elastic() + d.total();
  return (after - before) / incident_energy_;
}

ImpactRow ImpactTest::measure() const {
  const Simulation& sim = *sim_;
  const ParticleStore& p = sim.particles();
  ImpactRow r;
  r.step = sim.steps_done();
  r.time = time_since_launch();
  r.kinetic_energy = kinetic_energy(p);
  const PlanarWall& wall = sim.walls()[wall_];
  const double normal = -dot(wall.force, wall.normal);
  r.wall_force_normal = normal;
  r.wall_force_tangential = norm(wall.force + normal * wall.normal);
  r.contacts = contact_count(sim.pair_forces());
  if (const LiquidBonds* l = sim.liquid()) {
    const LiquidCounters c = l->counters(sim);
    r.bonds = c.bonds;
    r.bonds_broken_total = c.broken - broken_at_launch_;
  }
  const Fragments f = fragments();
  r.fragments = f.count();
  r.largest_fragment_mass_fraction = f.largest_mass_fraction();
  const std::vector<std::uint8_t> on_wall = captured();
  double captured_mass = 0.0, mass = 0.0, reach = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double m = 1.0 / p.inv_mass[i];
    mass += m;
    if (on_wall[i]) captured_mass += m;
    reach = std::max(reach, std::hypot(p.x[i] - centre_x_, p.y[i] - centre_y_));
  }
  r.captured_mass_fraction = captured_mass / mass;
  r.expansion = diameter_ > 0.0 ? reach / (0.5 * diameter_) : 0.0;
  r.internal_kinetic_energy = internal_kinetic_energy(p, f);
  r.energy_dissipated = budget_.started() ? budget_.dissipated().total() : 0.0;
  r.energy_balance_error = budget_.started() ? balance_error() : 0.0;
  return r;
}

void ImpactTest::record_row() {
  const ImpactRow row = measure();
  series_.push_back(row);
  expansion_max_ = std::max(expansion_max_, row.expansion);
  // The end: nothing formed or broke and the internal motion stayed below the threshold at every
  // check for quiet_time.
  std::uint64_t events = 0;
  if (const LiquidBonds* l = sim_->liquid()) {
    const LiquidCounters c = l->counters(*sim_);
    events = c.formed + c.broken;
  }
  // Before the first touch of the wall the granule is in flight: nothing has happened yet.
  hit_ = hit_ || row.wall_force_normal != 0.0 || row.captured_mass_fraction > 0.0;
  if (!hit_ || events != events_seen_ ||
      row.internal_kinetic_energy >= kRestFraction * incident_energy_)
    quiet_since_ = row.time;
  events_seen_ = events;
  if (end_ == End::running && row.time - quiet_since_ >= quiet_time_) end_ = End::at_rest;
}

nlohmann::json ImpactTest::protocol_json() const {
  return {{"diameter", diameter_},
          {"impact_velocity", config_.impact.velocity},
          {"impact_angle", config_.impact.angle},
          {"wall_gap", config_.impact.gap.value_or(0.5 * config_.particles.d_max)},
          {"duration_max", duration_},
          {"quiet_time", quiet_time_},
          {"rest_threshold_over_incident_energy", kRestFraction},
          {"relax_steps", launch_step_},
          {"relax_converged", relaxed_},
          {"relax_energy_threshold_per_particle", relax_energy_},
          {"mean_radius", mean_radius_},
          {"liquid",
           {{"amount", to_string(config_.liquid.amount)},
            {"liquid_volume", wetting_.liquid_volume},
            {"volume_ratio", wetting_.volume_ratio},
            {"rupture_distance_at_activation", wetting_.rupture_distance},
            {"bonds_at_activation", wetting_.bonds}}},
          {"stability", limits_.to_json()}};
}

nlohmann::json ImpactTest::summary_json() const {
  const Simulation& sim = *sim_;
  const ParticleStore& p = sim.particles();
  const Fragments f = fragments();
  // Damage: the initial bonds whose pair holds no bond at the end (both lists ascending).
  const std::vector<std::uint64_t> now = bond_keys();
  std::size_t kept = 0;
  for (std::size_t a = 0, b = 0; a < initial_bonds_.size(); ++a) {
    while (b < now.size() && now[b] < initial_bonds_[a])
      ++b;
    if (b < now.size() && now[b] == initial_bonds_[a]) ++kept;
  }
  const double damage = initial_bonds_.empty() ? 0.0
                                               : static_cast<double>(initial_bonds_.size() - kept) /
                                                     static_cast<double>(initial_bonds_.size());
  const ImpactRow last = measure();
  // Restitution: the largest fragment's centre of mass, its velocity along the wall's normal over
  // the incident normal speed.
  double mass = 0.0, vz = 0.0;
  const std::size_t largest = f.count() > 0 ? f.largest() : 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (static_cast<std::size_t>(f.of[i]) == largest) {
      const double m = 1.0 / p.inv_mass[i];
      mass += m;
      vz += m * p.vz[i];
    }
  const double incident_normal =
      config_.impact.velocity * std::cos(config_.impact.angle * std::numbers::pi / 180.0);
  const StoredEnergy stored = stored_energy(sim);
  const DissipatedEnergy& d = budget_.dissipated();
  const double bridges = d.capillary - (stored.capillary - at_launch_.capillary);
  const double particle_steps =
      static_cast<double>(p.size()) * static_cast<double>(sim.steps_done());
  return {{"impact_velocity", config_.impact.velocity},
          {"impact_angle", config_.impact.angle},
          {"damage_ratio", damage},
          {"initial_bonds", initial_bonds_.size()},
          {"final_bonds", now.size()},
          {"bonds_broken_total", last.bonds_broken_total},
          {"fragments", f.count()},
          {"fines", f.fines()},
          {"largest_fragment_mass_fraction", f.largest_mass_fraction()},
          {"capture_ratio", last.captured_mass_fraction},
          {"expansion_max", std::max(expansion_max_, last.expansion)},
          {"restitution", mass > 0.0 && incident_normal > 0.0 ? vz / mass / incident_normal : 0.0},
          {"regime", std::string(fragmentation_regime(f.largest_mass_fraction()))},
          {"energy_incident", incident_energy_},
          {"energy_final_kinetic", stored.kinetic},
          {"energy_elastic_initial", at_launch_.elastic()},
          {"energy_elastic_final", stored.elastic()},
          {"energy_capillary_initial", at_launch_.capillary},
          {"energy_capillary_final", stored.capillary},
          {"energy_dissipated_normal", d.normal},
          {"energy_dissipated_tangential", d.tangential},
          {"energy_dissipated_sliding", d.sliding},
          {"energy_dissipated_viscous", d.viscous},
          {"energy_capillary_work", d.capillary},
          {"energy_bridges", bridges},
          {"energy_balance_error", balance_error()},
          {"particles", p.size()},
          {"diameter", diameter_},
          {"dt", sim.dt()},
          {"steps", sim.steps_done()},
          {"impact_steps", sim.steps_done() - launch_step_},
          {"impact_time", time_since_launch()},
          {"wall_seconds", wall_seconds_},
          {"particle_steps_per_second", wall_seconds_ > 0 ? particle_steps / wall_seconds_ : 0.0},
          {"end", end_ == End::at_rest        ? "at_rest"
                  : end_ == End::duration_max ? "duration_max"
                                              : "running"},
          {"lost_bonds", sim.lost_bonds()}};
}

std::string ImpactTest::fragments_csv() const {
  const ParticleStore& p = sim_->particles();
  const Fragments f = fragments();
  const std::vector<std::uint8_t> on_wall = captured();
  const std::size_t n = f.count();
  std::vector<Vec3> x(n), v(n);
  std::vector<std::uint8_t> held(n, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto k = static_cast<std::size_t>(f.of[i]);
    const double m = 1.0 / p.inv_mass[i];
    x[k] += m * p.position(i);
    v[k] += m * p.velocity(i);
    held[k] = held[k] || on_wall[i];
  }
  std::string out = "id,particles,mass,x,y,z,vx,vy,vz,captured\n";
  for (std::size_t k = 0; k < n; ++k) {
    const double inv = 1.0 / f.mass[k];
    out += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", k, f.particles[k], f.mass[k],
                       inv * x[k].x, inv * x[k].y, inv * x[k].z, inv * v[k].x, inv * v[k].y,
                       inv * v[k].z, held[k] ? 1 : 0);
  }
  return out;
}

std::string ImpactTest::save() const {
  io::BinaryWriter w;
  w.put(kProtocolTag);
  w.put_string(to_toml(config_));
  w.put_string(limits_.to_json().dump());
  sim_->save(w);
  w.put(static_cast<std::uint8_t>(phase_));
  w.put(static_cast<std::uint8_t>(end_));
  w.put(static_cast<std::uint8_t>(relaxed_ ? 1 : 0));
  w.put(static_cast<std::uint8_t>(hit_ ? 1 : 0));
  w.put<std::uint64_t>(wall_);
  for (double v : {mean_radius_,
                   relax_energy_,
                   wall_seconds_,
                   diameter_,
                   incident_energy_,
                   duration_,
                   quiet_time_,
                   centre_x_,
                   centre_y_,
                   expansion_max_,
                   quiet_since_,
                   at_launch_.kinetic,
                   at_launch_.elastic_normal,
                   at_launch_.elastic_tangential,
                   at_launch_.capillary,
                   wetting_.liquid_volume,
                   wetting_.volume_ratio,
                   wetting_.rupture_distance,
                   wetting_.pendular.pendular_fraction,
                   wetting_.pendular.largest})
    w.put(v);
  for (std::uint64_t v : {relax_steps_max_, launch_step_, broken_at_launch_, events_seen_,
                          wetting_.bonds, static_cast<std::uint64_t>(wetting_.pendular.bonds)})
    w.put(v);
  w.put_vector(initial_bonds_);
  budget_.save(w);
  w.put_vector(series_);
  return w.bytes();
}

std::unique_ptr<ImpactTest> ImpactTest::load(const std::string& payload,
                                             const std::string& origin) {
  io::BinaryReader r(payload, origin);
  if (r.get<std::uint32_t>() != kProtocolTag)
    throw InputError(origin + ": not an impact checkpoint");
  std::unique_ptr<ImpactTest> t(new ImpactTest());
  t->config_ = parse_config(r.get_string(), origin + " (its configuration)");
  const nlohmann::json limits = nlohmann::json::parse(r.get_string(), nullptr, false);
  try {
    t->limits_ = StabilityLimits::from_json(limits);
  } catch (const nlohmann::json::exception&) {
    throw InputError(origin + ": damaged (stability record)");
  }
  t->sim_ = Simulation::load(r);
  const auto phase = r.get<std::uint8_t>(), end = r.get<std::uint8_t>();
  if (phase > static_cast<std::uint8_t>(Phase::done) ||
      end > static_cast<std::uint8_t>(End::duration_max))
    throw InputError(origin + ": damaged (phase)");
  t->phase_ = static_cast<Phase>(phase);
  t->end_ = static_cast<End>(end);
  t->relaxed_ = r.get<std::uint8_t>() != 0;
  t->hit_ = r.get<std::uint8_t>() != 0;
  t->wall_ = r.get<std::uint64_t>();
  if (t->wall_ >= t->sim_->walls().size()) throw InputError(origin + ": damaged (wall)");
  for (double* v : {&t->mean_radius_,
                    &t->relax_energy_,
                    &t->wall_seconds_,
                    &t->diameter_,
                    &t->incident_energy_,
                    &t->duration_,
                    &t->quiet_time_,
                    &t->centre_x_,
                    &t->centre_y_,
                    &t->expansion_max_,
                    &t->quiet_since_,
                    &t->at_launch_.kinetic,
                    &t->at_launch_.elastic_normal,
                    &t->at_launch_.elastic_tangential,
                    &t->at_launch_.capillary,
                    &t->wetting_.liquid_volume,
                    &t->wetting_.volume_ratio,
                    &t->wetting_.rupture_distance,
                    &t->wetting_.pendular.pendular_fraction,
                    &t->wetting_.pendular.largest})
    *v = r.get<double>();
  std::uint64_t pendular_bonds = 0;
  for (std::uint64_t* v : {&t->relax_steps_max_, &t->launch_step_, &t->broken_at_launch_,
                           &t->events_seen_, &t->wetting_.bonds, &pendular_bonds})
    *v = r.get<std::uint64_t>();
  t->wetting_.pendular.bonds = pendular_bonds;
  r.get_vector(t->initial_bonds_);
  t->budget_.load(r);
  r.get_vector(t->series_);
  if (!r.done()) throw InputError(origin + ": damaged (trailing data)");
  return t;
}

}  // namespace agglo
