#include "agglo/experiments/compression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "agglo/base/errors.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/experiments/wetting.hpp"
#include "agglo/io/binary.hpp"
#include "agglo/laws/bridge_laws.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/measures/measure.hpp"
#include "agglo/measures/peak.hpp"
#include "agglo/measures/stress.hpp"

namespace agglo {

namespace {

constexpr std::uint32_t kProtocolTag = 0x41435034;  // "ACP4"
// Before the series had the platen contact's three columns; read, those rows hold 0 there.
constexpr std::uint32_t kProtocolTagWithoutPlatenContact = 0x41435033;  // "ACP3"

// A series row as ACP3 checkpoints hold it: SeriesRow's fields up to
// wet_coordination_without_rattlers, in that order.
struct SeriesRowWithoutPlatenContact {
  std::uint64_t step;
  double time, strain, gap, force_top, force_bottom, stress_wall, stress_internal,
      stress_internal_sphere, stress_ratio, stress_ratio_number, stress_ratio_volume,
      wet_coordination, contact_coordination;
  std::uint64_t bonds, bonds_formed, bonds_broken;
  double kinetic_energy, liquid_total, liquid_audit, packing_fraction,
      wet_coordination_without_rattlers;
};

static_assert(sizeof(SeriesRowWithoutPlatenContact) == offsetof(SeriesRow, platen_contacts),
              "an ACP3 series row is SeriesRow's fields up to the platen contact's");

SeriesRow from_row_without_platen_contact(const SeriesRowWithoutPlatenContact& o) {
  SeriesRow r;
  r.step = o.step;
  r.time = o.time, r.strain = o.strain, r.gap = o.gap, r.force_top = o.force_top;
  r.force_bottom = o.force_bottom, r.stress_wall = o.stress_wall;
  r.stress_internal = o.stress_internal, r.stress_internal_sphere = o.stress_internal_sphere;
  r.stress_ratio = o.stress_ratio, r.stress_ratio_number = o.stress_ratio_number;
  r.stress_ratio_volume = o.stress_ratio_volume, r.wet_coordination = o.wet_coordination;
  r.contact_coordination = o.contact_coordination;
  r.bonds = o.bonds, r.bonds_formed = o.bonds_formed, r.bonds_broken = o.bonds_broken;
  r.kinetic_energy = o.kinetic_energy, r.liquid_total = o.liquid_total;
  r.liquid_audit = o.liquid_audit, r.packing_fraction = o.packing_fraction;
  r.wet_coordination_without_rattlers = o.wet_coordination_without_rattlers;
  return r;
}

double lowest_surface(const ParticleStore& p) {
  double z = INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    z = std::min(z, p.z[i] - p.radius[i]);
  return z;
}
double highest_surface(const ParticleStore& p) {
  double z = -INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i)
    z = std::max(z, p.z[i] + p.radius[i]);
  return z;
}

}  // namespace

std::string series_header() {
  return "step,time,strain,gap,force_top,force_bottom,stress_wall,stress_internal,"
         "stress_internal_sphere,stress_ratio,wet_coordination,contact_coordination,bonds,"
         "bonds_formed,bonds_broken,kinetic_energy,liquid_total,liquid_audit,packing_fraction,"
         "stress_ratio_number,stress_ratio_volume,wet_coordination_without_rattlers,"
         "platen_contacts,platen_contact_radius,stress_platen_contact";
}

std::string series_line(const SeriesRow& r) {
  return fmt::format(
      "{},{},{},{},{},{},{},{},{},{},{},{},"
      "{},{},{},{},{},{},{},{},{},{},{},{},{}",
      r.step, r.time, r.strain, r.gap, r.force_top, r.force_bottom, r.stress_wall,
      r.stress_internal, r.stress_internal_sphere, r.stress_ratio, r.wet_coordination,
      r.contact_coordination, r.bonds, r.bonds_formed, r.bonds_broken, r.kinetic_energy,
      r.liquid_total, r.liquid_audit, r.packing_fraction, r.stress_ratio_number,
      r.stress_ratio_volume, r.wet_coordination_without_rattlers, r.platen_contacts,
      r.platen_contact_radius, r.stress_platen_contact);
}

CompressionTest::CompressionTest(const Config& config, ParticleStore granule) : config_(config) {
  if (config.compress.wet_platens)
    throw InputError(
        "compress.wet_platens = true: wet platens are not supported yet (the platens are dry, "
        "docs/model.md#liquid); set it to false");
  if (granule.size() < 2) throw InputError("the granule needs at least 2 particles");
  for (std::size_t i = 0; i < granule.size(); ++i) {
    granule.set_velocity(i, {});
    granule.set_angular_velocity(i, {});
  }
  granule.permute(cell_order(granule, 2.0 * granule.max_radius()));

  ContactParams contact = ContactParams::from(config);
  const double wall_friction = config.compress.wall_friction.value_or(contact.friction);
  const SizeClasses sizes{granule.min_radius(), granule.max_radius(), config.particles.density,
                          wall_friction};
  const bool scale_masses = config.compress.mass_scaling == MassScaling::damping;
  limits_ = choose_time_step(contact, sizes, config.run.dt, config.run.dt_max,
                             config.run.spring_safety, scale_masses);
  std::vector<double> mass_scale;
  if (scale_masses) mass_scale = damping_mass_scales(contact, sizes, granule, limits_.dt, limits_);
  if (limits_.mass_scaled_particles == 0) mass_scale.clear();  // real masses: the same bits

  double sum_r = 0, sum_r3 = 0, sum_r4 = 0;
  for (double r : granule.radius) {
    const double r3 = r * r * r;
    sum_r += r;
    sum_r3 += r3;
    sum_r4 += r3 * r;
  }
  mean_radius_ = sum_r / static_cast<double>(granule.size());
  volume_mean_radius_ = sum_r4 / sum_r3;  // as granule_measures sums it
  const double solid = agglo::liquid_volume(granule, 1.0);
  const double z_lo = lowest_surface(granule), z_hi = highest_surface(granule);

  const double skin = Simulation::default_skin(granule);
  sim_ = std::make_unique<Simulation>(std::move(granule), contact, limits_.dt, skin);
  sim_->set_mass_scale(std::move(mass_scale));
  PlanarWall bottom;
  bottom.name = "bottom";
  bottom.point = {0, 0, z_lo};
  bottom.normal = {0, 0, 1};
  bottom.friction = wall_friction;
  PlanarWall top = bottom;
  top.name = "top";
  top.point = {0, 0, z_hi};
  top.normal = {0, 0, -1};
  bottom_ = sim_->add_wall(bottom);
  top_ = sim_->add_wall(top);

  const Wetting wetting = wet_granule(*sim_, config, solid);
  liquid_volume_ = wetting.liquid_volume;
  liquid_volume_ratio_ = wetting.volume_ratio;
  activation_rupture_distance_ = wetting.rupture_distance;
  activation_bonds_ = wetting.bonds;
  pendular_ = wetting.pendular;
  derive(config);
}

void CompressionTest::derive(const Config& config) {
  relax_energy_ = rest_energy_per_particle(ContactParams::from(config), mean_radius_);
  relax_steps_max_ = static_cast<std::uint64_t>(std::ceil(config.compress.relax_time / limits_.dt));
  sigma_c_number_ = config.capillary.surface_tension / mean_radius_;
  sigma_c_volume_ = config.capillary.surface_tension / volume_mean_radius_;
  sigma_c_ = config.measure.mean_radius == MeanRadius::volume ? sigma_c_volume_ : sigma_c_number_;
  if (!config.compress.platen_speed && !(sigma_c_number_ > 0.0))
    throw InputError(
        "compress.inertial_number needs capillary.surface_tension > 0 (sigma_c = gamma_s / <R>); "
        "set compress.platen_speed instead");
}

bool CompressionTest::advance(std::uint64_t steps) {
  Simulation& sim = *sim_;
  std::uint64_t left = steps;
  while (left > 0 && phase_ != Phase::done) {
    if (phase_ == Phase::relax) {
      if (sim.steps_done() >= relax_steps_max_) {
        start_loading();
        return false;  // observers see the start of loading
      }
      sim.step();
      --left;
      if (sim.steps_done() % kRelaxCheckEvery == 0) {
        const double per_particle =
            kinetic_energy(sim.particles()) / static_cast<double>(sim.particles().size());
        if (per_particle < relax_energy_) {
          relaxed_ = true;
          start_loading();
          return false;  // observers see the start of loading
        }
      }
      continue;
    }
    sim.step();
    --left;
    const std::uint64_t done = loading_steps_done();
    const auto every = static_cast<std::uint64_t>(config_.compress.output_every);
    if (done % every == 0 || done == loading_steps_) record_row();
    if (done >= loading_steps_) phase_ = Phase::done;
  }
  return phase_ == Phase::done;
}

void CompressionTest::start_loading() {
  Simulation& sim = *sim_;
  const double z_lo = lowest_surface(sim.particles()), z_hi = highest_surface(sim.particles());
  sim.walls()[bottom_].point = {0, 0, z_lo};
  sim.walls()[top_].point = {0, 0, z_hi};
  h0_ = z_hi - z_lo;
  diameter_ = h0_;
  // The platen forces of the first row must belong to the platens where they now are.
  sim.prime_forces();
  if (config_.compress.platen_speed) {
    platen_speed_ = *config_.compress.platen_speed;
  } else {
    // I = strain rate <d> sqrt(rho / sigma_c) (docs/model.md#compression), strain rate = v_p / h_0,
    // on the number mean whichever mean normalises the stress (measure.mean_radius changes no run).
    const double rate =
        config_.compress.inertial_number /
        (2.0 * mean_radius_ * std::sqrt(config_.particles.density / sigma_c_number_));
    platen_speed_ = rate * h0_;
  }
  inertial_number_ = sigma_c_number_ > 0.0
                         ? platen_speed_ / h0_ * 2.0 * mean_radius_ *
                               std::sqrt(config_.particles.density / sigma_c_number_)
                         : 0.0;
  sim.walls()[top_].velocity = {0, 0, -platen_speed_};
  const double travel = h0_ * (1.0 - std::exp(-config_.compress.strain_max));
  loading_steps_ = std::max<std::uint64_t>(
      1, static_cast<std::uint64_t>(std::ceil(travel / platen_speed_ / sim.dt())));
  load_start_step_ = sim.steps_done();
  phase_ = Phase::load;
  const GranuleMeasures granule = granule_measures(sim.particles(), diameter_);
  start_phi_ = granule.packing_fraction;
  start_phi_outer_ = granule.packing_fraction_outer;
  if (const LiquidBonds* l = sim.liquid()) {
    const LiquidCounters c = l->counters(sim);
    start_wet_z_ = c.wet_coordination;
    start_wet_z_without_rattlers_ = c.wet_coordination_without_rattlers;
    start_contact_z_ = c.contact_coordination;
  } else {
    start_contact_z_ = 2.0 * static_cast<double>(contact_count(sim.pair_forces())) /
                       static_cast<double>(sim.particles().size());
  }
  record_row();
}

void CompressionTest::record_row() {
  // Every row's liquid audit counts towards the run's maximum (docs/model.md#how-it-is-shared-out:
  // checked every output interval in release builds, every step in debug ones).
  if (LiquidBonds* l = sim_->liquid()) l->audit(*sim_);
  series_.push_back(measure());
}

std::uint64_t CompressionTest::loading_steps_done() const {
  return phase_ == Phase::relax ? 0 : sim_->steps_done() - load_start_step_;
}

double CompressionTest::platen_gap() const {
  return sim_->walls()[top_].point.z - sim_->walls()[bottom_].point.z;
}

double CompressionTest::strain() const {
  return h0_ > 0.0 ? -std::log(platen_gap() / h0_) : 0.0;
}

SeriesRow CompressionTest::measure() const {
  const Simulation& sim = *sim_;
  SeriesRow r;
  r.step = sim.steps_done();
  r.time = static_cast<double>(loading_steps_done()) * sim.dt();
  r.gap = platen_gap();
  r.strain = strain();
  // Compressive loads: the particles push the top platen up and the bottom one down.
  r.force_top = sim.walls()[top_].force.z;
  r.force_bottom = -sim.walls()[bottom_].force.z;
  const double area = std::numbers::pi * diameter_ * diameter_ / 4.0;
  r.stress_wall = r.force_top / area;
  const double moment = stress_moment(sim)(2, 2);
  r.stress_internal = moment / (area * r.gap);
  r.stress_internal_sphere = moment / (std::numbers::pi * std::pow(diameter_, 3) / 6.0);
  r.stress_ratio = sigma_c_ > 0.0 ? r.stress_wall / sigma_c_ : 0.0;
  r.stress_ratio_number = sigma_c_number_ > 0.0 ? r.stress_wall / sigma_c_number_ : 0.0;
  r.stress_ratio_volume = sigma_c_volume_ > 0.0 ? r.stress_wall / sigma_c_volume_ : 0.0;
  const PlatenContact contact = platen_contact(sim.particles(), sim.walls()[top_]);
  r.platen_contacts = contact.particles;
  r.platen_contact_radius = contact.radius;
  if (contact.radius > 0.0)
    r.stress_platen_contact = r.force_top / (std::numbers::pi * contact.radius * contact.radius);
  r.kinetic_energy = kinetic_energy(sim.particles());
  r.packing_fraction = granule_measures(sim.particles(), diameter_).packing_fraction;
  const double n = static_cast<double>(sim.particles().size());
  if (const LiquidBonds* l = sim.liquid()) {
    const LiquidCounters c = l->counters(sim);
    r.wet_coordination = c.wet_coordination;
    r.wet_coordination_without_rattlers = c.wet_coordination_without_rattlers;
    r.contact_coordination = c.contact_coordination;
    r.bonds = c.bonds;
    r.bonds_formed = c.formed;
    r.bonds_broken = c.broken;
    r.liquid_total = l->liquid_total(sim);
    r.liquid_audit = std::abs(r.liquid_total - liquid_volume_) / liquid_volume_;
  } else {
    r.contact_coordination = 2.0 * static_cast<double>(contact_count(sim.pair_forces())) / n;
  }
  return r;
}

nlohmann::json CompressionTest::protocol_json() const {
  return {{"initial_gap", h0_},
          {"diameter", diameter_},
          {"platen_speed", platen_speed_},
          {"inertial_number", inertial_number_},
          {"strain_rate", h0_ > 0 ? platen_speed_ / h0_ : 0.0},
          {"loading_steps", loading_steps_},
          {"relax_steps", load_start_step_},
          {"relax_converged", relaxed_},
          {"relax_energy_threshold_per_particle", relax_energy_},
          {"sigma_c", sigma_c_},
          {"mean_radius", mean_radius_},
          {"liquid", liquid_json()},
          {"liquid_volume", liquid_volume_},
          {"stability", limits_.to_json()},
          {"peak_smoothing_half_window_rows", peak_half_window(series_.size())}};
}

nlohmann::json CompressionTest::liquid_json() const {
  nlohmann::json j = {
      {"amount", to_string(config_.liquid.amount)},
      {"liquid_volume", liquid_volume_},
      {"volume_ratio", liquid_volume_ratio_},
      {"rupture_distance_at_activation", activation_rupture_distance_},
      {"rupture_distance_over_d_max", activation_rupture_distance_ / config_.particles.d_max},
      {"bonds_at_activation", activation_bonds_},
      {"pendular_limit", kPendularVolumeLimit},
      {"pendular_fraction_at_activation", pendular_.pendular_fraction},
      {"largest_bond_volume_over_r_min_cubed", pendular_.largest}};
  if (config_.liquid.debonding_distance)
    j["debonding_distance"] = *config_.liquid.debonding_distance;
  return j;
}

RunSummary CompressionTest::summary() const {
  std::vector<double> strain, stress;
  for (const SeriesRow& r : series_) {
    strain.push_back(r.strain);
    stress.push_back(r.stress_wall);
  }
  const Peak peak = find_peak(strain, stress);
  const Simulation& sim = *sim_;
  const double particle_steps =
      static_cast<double>(sim.particles().size()) * static_cast<double>(sim.steps_done());
  const LiquidBonds* l = sim.liquid();
  const auto ratio = [&](double sigma_c) { return sigma_c > 0.0 ? peak.value / sigma_c : 0.0; };
  RunSummary s;
  s.peak_found = peak.found;
  s.peak_stress = peak.value;
  s.peak_stress_ratio = ratio(sigma_c_);
  s.peak_stress_ratio_number = ratio(sigma_c_number_);
  s.peak_stress_ratio_volume = ratio(sigma_c_volume_);
  s.peak_strain = peak.strain;
  s.sigma_c = sigma_c_;
  s.sigma_c_number = sigma_c_number_;
  s.sigma_c_volume = sigma_c_volume_;
  s.mean_radius_convention = to_string(config_.measure.mean_radius);
  s.packing_fraction = start_phi_;
  s.packing_fraction_outer = start_phi_outer_;
  s.wet_coordination = start_wet_z_;
  s.wet_coordination_without_rattlers = start_wet_z_without_rattlers_;
  s.contact_coordination = start_contact_z_;
  s.particles = sim.particles().size();
  s.diameter = diameter_;
  s.mean_radius = mean_radius_;
  s.volume_mean_radius = volume_mean_radius_;
  s.liquid_volume = liquid_volume_;
  s.liquid_audit_max_rel_error = l ? l->max_audit_error() : 0.0;
  s.inertial_number = inertial_number_;
  s.platen_speed = platen_speed_;
  s.dt = sim.dt();
  s.steps = sim.steps_done();
  s.wall_seconds = wall_seconds_;
  s.particle_steps_per_second = wall_seconds_ > 0 ? particle_steps / wall_seconds_ : 0.0;
  s.lost_bonds = sim.lost_bonds();
  s.liquid = liquid_json();
  return s;
}

std::string CompressionTest::save() const {
  io::BinaryWriter w;
  w.put(kProtocolTag);
  w.put_string(to_toml(config_));
  w.put_string(limits_.to_json().dump());
  sim_->save(w);
  w.put(static_cast<std::uint8_t>(phase_));
  w.put(static_cast<std::uint8_t>(relaxed_ ? 1 : 0));
  w.put<std::uint64_t>(top_);
  w.put<std::uint64_t>(bottom_);
  for (double v : {h0_,
                   diameter_,
                   mean_radius_,
                   sigma_c_,
                   platen_speed_,
                   inertial_number_,
                   liquid_volume_,
                   relax_energy_,
                   start_phi_,
                   start_phi_outer_,
                   start_wet_z_,
                   start_contact_z_,
                   wall_seconds_,
                   volume_mean_radius_,
                   sigma_c_number_,
                   sigma_c_volume_,
                   liquid_volume_ratio_,
                   activation_rupture_distance_,
                   start_wet_z_without_rattlers_,
                   pendular_.pendular_fraction,
                   pendular_.largest})
    w.put(v);
  w.put<std::uint64_t>(activation_bonds_);
  w.put<std::uint64_t>(pendular_.bonds);
  for (std::uint64_t v : {relax_steps_max_, load_start_step_, loading_steps_})
    w.put(v);
  w.put_vector(series_);
  return w.bytes();
}

std::unique_ptr<CompressionTest> CompressionTest::load(const std::string& payload,
                                                       const std::string& origin) {
  io::BinaryReader r(payload, origin);
  const auto tag = r.get<std::uint32_t>();
  if (tag != kProtocolTag && tag != kProtocolTagWithoutPlatenContact)
    throw InputError(origin + ": not a compression checkpoint");
  std::unique_ptr<CompressionTest> t(new CompressionTest());
  t->config_ = parse_config(r.get_string(), origin + " (its configuration)");
  const nlohmann::json limits = nlohmann::json::parse(r.get_string(), nullptr, false);
  try {
    t->limits_ = StabilityLimits::from_json(limits);
  } catch (const nlohmann::json::exception&) {
    throw InputError(origin + ": damaged (stability record)");
  }
  t->sim_ = Simulation::load(r);
  const auto phase = r.get<std::uint8_t>();
  if (phase > static_cast<std::uint8_t>(Phase::done))
    throw InputError(origin + ": damaged (phase)");
  t->phase_ = static_cast<Phase>(phase);
  t->relaxed_ = r.get<std::uint8_t>() != 0;
  t->top_ = r.get<std::uint64_t>();
  t->bottom_ = r.get<std::uint64_t>();
  if (t->top_ >= t->sim_->walls().size() || t->bottom_ >= t->sim_->walls().size())
    throw InputError(origin + ": damaged (platens)");
  for (double* v : {&t->h0_,
                    &t->diameter_,
                    &t->mean_radius_,
                    &t->sigma_c_,
                    &t->platen_speed_,
                    &t->inertial_number_,
                    &t->liquid_volume_,
                    &t->relax_energy_,
                    &t->start_phi_,
                    &t->start_phi_outer_,
                    &t->start_wet_z_,
                    &t->start_contact_z_,
                    &t->wall_seconds_,
                    &t->volume_mean_radius_,
                    &t->sigma_c_number_,
                    &t->sigma_c_volume_,
                    &t->liquid_volume_ratio_,
                    &t->activation_rupture_distance_,
                    &t->start_wet_z_without_rattlers_,
                    &t->pendular_.pendular_fraction,
                    &t->pendular_.largest})
    *v = r.get<double>();
  t->activation_bonds_ = r.get<std::uint64_t>();
  t->pendular_.bonds = r.get<std::uint64_t>();
  for (std::uint64_t* v : {&t->relax_steps_max_, &t->load_start_step_, &t->loading_steps_})
    *v = r.get<std::uint64_t>();
  if (tag == kProtocolTag) {
    r.get_vector(t->series_);
  } else {
    std::vector<SeriesRowWithoutPlatenContact> rows;
    r.get_vector(rows);
    t->series_.clear();
    for (const SeriesRowWithoutPlatenContact& row : rows)
      t->series_.push_back(from_row_without_platen_contact(row));
  }
  if (!r.done()) throw InputError(origin + ": damaged (trailing data)");
  return t;
}

}  // namespace agglo
