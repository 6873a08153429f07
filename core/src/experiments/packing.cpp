#include "agglo/experiments/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/reduce.hpp"
#include "agglo/engine/cells.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/experiments/fire.hpp"
#include "agglo/experiments/overlap.hpp"
#include "agglo/experiments/size_distribution.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact_laws.hpp"
#include "agglo/measures/geometry.hpp"
#include "agglo/measures/measure.hpp"

namespace agglo {

std::vector<double> sample_diameters(std::size_t n, double d_min, double d_max, Random& rng) {
  std::vector<double> d(n);
  for (double& v : d)
    v = diameter_from_uniform(rng.uniform(), d_min, d_max);
  return d;
}

namespace {

// A uniform grid of cubic cells of edge >= the largest diameter, holding the spheres placed so
// far as linked lists: a new sphere can only overlap spheres of its own and adjacent cells.
class PlacementGrid {
 public:
  PlacementGrid(double box_edge, double min_cell_edge, std::size_t capacity)
      : cells_(std::max(1, static_cast<int>(std::floor(box_edge / min_cell_edge)))),
        edge_(box_edge / cells_),
        head_(static_cast<std::size_t>(cells_) * cells_ * cells_, -1),
        next_(capacity, -1) {}

  bool fits(const ParticleStore& p, Vec3 at, double r) const {
    const int c[3] = {cell(at.x), cell(at.y), cell(at.z)};
    for (int z = std::max(0, c[2] - 1); z <= std::min(cells_ - 1, c[2] + 1); ++z)
      for (int y = std::max(0, c[1] - 1); y <= std::min(cells_ - 1, c[1] + 1); ++y)
        for (int x = std::max(0, c[0] - 1); x <= std::min(cells_ - 1, c[0] + 1); ++x)
          for (int k = head_[index(x, y, z)]; k >= 0; k = next_[k]) {
            const double reach = r + p.radius[k];
            if (norm2(p.position(k) - at) < reach * reach) return false;
          }
    return true;
  }

  void insert(Vec3 at, int k) {
    const std::size_t c = index(cell(at.x), cell(at.y), cell(at.z));
    next_[k] = head_[c];
    head_[c] = k;
  }

 private:
  int cell(double v) const { return std::clamp(static_cast<int>(v / edge_), 0, cells_ - 1); }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * cells_ + y) * cells_ + x;
  }
  int cells_;
  double edge_;
  std::vector<int> head_, next_;
};

}  // namespace

Placement random_placement(const std::vector<double>& diameters, double packing_fraction,
                           double density, Random& rng, int max_tries) {
  if (diameters.empty()) throw InputError("random placement: no particles");
  if (!(packing_fraction > 0.0 && packing_fraction < 1.0))
    throw InputError(
        fmt::format("pack.packing_fraction_start = {}: must be in (0, 1)", packing_fraction));
  double solid = 0.0;
  for (double d : diameters)
    solid += sphere_volume(0.5 * d);
  const double d_max = *std::max_element(diameters.begin(), diameters.end());
  const double edge = std::cbrt(solid / packing_fraction);
  if (edge <= d_max)
    throw InputError(fmt::format(
        "pack.packing_fraction_start = {}: the box ({:.3g} m) would be smaller than the largest "
        "particle ({:.3g} m); use more particles (pack.particles) or a lower start fraction",
        packing_fraction, edge, d_max));

  // Largest first: the order is by diameter, then by draw, so it is fully determined.
  std::vector<std::size_t> order(diameters.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diameters[a] > diameters[b]; });

  Placement out;
  out.box = {{0, 0, 0}, {edge, edge, edge}};
  out.particles.reserve(diameters.size());
  PlacementGrid grid(edge, d_max, diameters.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double r = 0.5 * diameters[order[k]];
    bool placed = false;
    for (int t = 0; t < max_tries && !placed; ++t) {
      const Vec3 at{rng.uniform(r, edge - r), rng.uniform(r, edge - r), rng.uniform(r, edge - r)};
      if (!grid.fits(out.particles, at, r)) continue;
      out.particles.add(static_cast<std::int64_t>(order[k]) + 1, at, r, density);
      grid.insert(at, static_cast<int>(k));
      placed = true;
    }
    if (!placed)
      throw InputError(fmt::format(
          "pack.packing_fraction_start = {}: random sequential placement found no free place "
          "for particle {} of {} (diameter {:.3g} m) in {} tries; it saturates near 0.38 for "
          "equal spheres, so use a lower start fraction (the default is 0.3)",
          packing_fraction, k + 1, order.size(), 2 * r, max_tries));
  }
  return out;
}

bool any_overlap(const ParticleStore& particles) {
  return first_overlap(particles, 0.0).has_value();
}

namespace {
nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
}  // namespace

nlohmann::json CoreMeasures::to_json() const {
  return {{"region_lo", {region.lo.x, region.lo.y, region.lo.z}},
          {"region_hi", {region.hi.x, region.hi.y, region.hi.z}},
          {"particles", particles},
          {"rattlers", rattlers},
          {"packing_fraction", finite_or_null(packing_fraction)},
          {"coordination", finite_or_null(coordination)}};
}

CoreMeasures core_measures(const ParticleStore& p, const PairList& pairs, const PairForces& f,
                           const Box& walls, double margin) {
  CoreMeasures out;
  const Vec3 m{margin, margin, margin};
  out.region = {walls.lo + m, walls.hi - m};
  const Vec3 size = out.region.size();
  if (!(size.x > 0 && size.y > 0 && size.z > 0)) {
    out.packing_fraction = out.coordination = std::numeric_limits<double>::quiet_NaN();
    return out;
  }

  std::vector<int> contacts(p.size(), 0);
  for (std::size_t q = 0; q < pairs.size(); ++q)
    if (f.gap[q] < 0.0) {
      ++contacts[pairs.first[q]];
      ++contacts[pairs.second[q]];
    }
  double solid = 0.0;
  std::size_t counted = 0, sum = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.position(i);
    solid += sphere_box_volume(x, p.radius[i], out.region);
    if (!(x.x > out.region.lo.x && x.x < out.region.hi.x && x.y > out.region.lo.y &&
          x.y < out.region.hi.y && x.z > out.region.lo.z && x.z < out.region.hi.z))
      continue;
    ++out.particles;
    if (contacts[i] < 2) {
      ++out.rattlers;
      continue;
    }
    ++counted;
    sum += static_cast<std::size_t>(contacts[i]);
  }
  out.packing_fraction = solid / out.region.volume();
  out.coordination = counted ? static_cast<double>(sum) / static_cast<double>(counted) : 0.0;
  return out;
}

nlohmann::json RestCriteria::to_json() const {
  return {{"kinetic_ratio", kinetic_ratio},
          {"unbalanced_ratio", unbalanced_ratio},
          {"pressure_tolerance", pressure_tolerance},
          {"checks", checks}};
}

bool RestMeasures::at_rest(const RestCriteria& c) const {
  return kinetic_ratio < c.kinetic_ratio && unbalanced_ratio < c.unbalanced_ratio &&
         pressure_error < c.pressure_tolerance;
}

nlohmann::json RestMeasures::to_json() const {
  return {{"kinetic_energy", kinetic_energy},
          {"elastic_energy", elastic_energy},
          {"kinetic_ratio", finite_or_null(kinetic_ratio)},
          {"unbalanced_ratio", finite_or_null(unbalanced_ratio)},
          {"pressure_error", pressure_error},
          {"contacts", contacts},
          {"rattlers", rattlers}};
}

namespace {

struct ContactSums {
  double elastic = 0, force = 0;  // (J), (N)
  std::size_t count = 0;
  ContactSums& operator+=(const ContactSums& o) {
    elastic += o.elastic;
    force += o.force;
    count += o.count;
    return *this;
  }
};

}  // namespace

RestMeasures rest_measures(const Simulation& sim, const BoxServo& servo) {
  RestMeasures out;
  const ParticleStore& p = sim.particles();
  const PairForces& f = sim.pair_forces();
  const double k_n = sim.params().k_n;
  const ContactSums pairs = ordered_sum<ContactSums>(f.gap.size(), [&](std::size_t q) {
    const double h = f.gap[q];
    if (!(h < 0.0)) return ContactSums{};
    return ContactSums{0.5 * k_n * h * h, std::abs(f.normal(q)), 1};
  });
  std::vector<int> contacts(p.size(), 0);
  for (std::size_t q = 0; q < f.gap.size(); ++q)
    if (f.gap[q] < 0.0) {
      ++contacts[sim.pairs().first[q]];
      ++contacts[sim.pairs().second[q]];
    }
  ContactSums total = pairs;
  for (std::size_t w = servo.first_wall(); w < servo.first_wall() + 6; ++w) {
    const PlanarWall& wall = sim.walls()[w];
    const WallContacts& wc = sim.wall_contacts()[w];
    total += ordered_sum<ContactSums>(p.size(), [&](std::size_t i) {
      const double h = wall.gap(p.position(i), p.radius[i]);
      if (!(h < 0.0)) return ContactSums{};
      return ContactSums{
          0.5 * k_n * h * h,
          std::abs(dot(wall.normal, Vec3{wc.force_x[i], wc.force_y[i], wc.force_z[i]})), 1};
    });
    for (std::size_t i = 0; i < p.size(); ++i)
      if (wall.gap(p.position(i), p.radius[i]) < 0.0) ++contacts[i];
  }
  struct Unbalanced {
    double force = 0;
    std::size_t particles = 0;
    Unbalanced& operator+=(const Unbalanced& o) {
      force += o.force;
      particles += o.particles;
      return *this;
    }
  };
  const int stable = sim.params().friction > 0.0 ? 2 : 4;
  const Unbalanced unbalanced = ordered_sum<Unbalanced>(p.size(), [&](std::size_t i) {
    if (contacts[i] < stable) return Unbalanced{};
    return Unbalanced{std::sqrt(p.fx[i] * p.fx[i] + p.fy[i] * p.fy[i] + p.fz[i] * p.fz[i]), 1};
  });
  out.rattlers = p.size() - unbalanced.particles;
  out.kinetic_energy = kinetic_energy(p);
  out.elastic_energy = total.elastic;
  out.contacts = pairs.count;
  constexpr double inf = std::numeric_limits<double>::infinity();
  out.kinetic_ratio = total.elastic > 0 ? out.kinetic_energy / total.elastic : inf;
  out.unbalanced_ratio = total.count > 0 && total.force > 0 && unbalanced.particles > 0
                             ? (unbalanced.force / static_cast<double>(unbalanced.particles)) /
                                   (total.force / static_cast<double>(total.count))
                             : inf;
  const Vec3 s = servo.measure_stress(sim);
  const double target = servo.params().pressure;
  out.pressure_error = std::abs((s.x + s.y + s.z) / 3.0 - target) / target;
  return out;
}

namespace {

void scale_velocities(ParticleStore& p, double factor) {
  const std::size_t n = p.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] *= factor;
    p.vy[i] *= factor;
    p.vz[i] *= factor;
    p.wx[i] *= factor;
    p.wy[i] *= factor;
    p.wz[i] *= factor;
  }
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// 0 at `start` decades above the threshold, 1 at the threshold (log scale).
double closeness(double value, double threshold, double decades) {
  if (!std::isfinite(value)) return 0.0;
  if (value <= threshold) return 1.0;
  return std::clamp(1.0 - std::log10(value / threshold) / decades, 0.0, 1.0);
}

double fraction_done(const BoxServo& servo, const RestMeasures& m, const RestCriteria& c,
                     double start_fraction) {
  if (servo.phase() != ServoPhase::regulate) {
    // Until jamming: the share of the way from the start fraction to a typical jammed 0.64.
    const double way =
        std::log(servo.box_packing_fraction() / start_fraction) / std::log(0.64 / start_fraction);
    return 0.5 * std::clamp(way, 0.0, 0.99);
  }
  const double worst = std::min({closeness(m.kinetic_ratio, c.kinetic_ratio, 4.0),
                                 closeness(m.unbalanced_ratio, c.unbalanced_ratio, 3.0),
                                 closeness(m.pressure_error, c.pressure_tolerance, 2.0)});
  return 0.5 + 0.5 * worst;
}

}  // namespace

PackResult make_packing(const Config& config, const PackTuning& tuning,
                        const PackObserver& observer) {
  PackResult result;
  result.tuning = tuning;
  const auto start = std::chrono::steady_clock::now();

  const double d_max = config.particles.d_max, d_min = d_max / config.particles.size_ratio;
  const double density = config.particles.density;
  Random rng(config.run.seed);
  const std::vector<double> diameters =
      sample_diameters(static_cast<std::size_t>(config.pack.particles), d_min, d_max, rng);
  Placement placement =
      random_placement(diameters, config.pack.packing_fraction_start, density, rng);
  placement.particles.permute(cell_order(placement.particles, d_max));
  result.placement_seconds = seconds_since(start);

  const auto compaction_start = std::chrono::steady_clock::now();
  ContactParams contact = ContactParams::from(config);
  contact.friction = config.pack.friction;  // cohesion is off: no liquid is ever activated,
  contact.laws.set(kBridgeViscosity, 0.0);  // so no bridge and no lubrication either
  // A packing is a geometry: it is made with the paper's springs whatever contact laws the
  // compression takes (contact.normal, contact.tangential), so that every law crushes the same
  // granules.
  contact.normal_law = law_index<NormalLaws>(LinearNormal::name);
  contact.tangential_law = law_index<TangentialLaws>(LinearTangential::name);
  const ParticleStore& p0 = placement.particles;
  // Frictionless (walls too): the tangential law carries no force whatever k_t and gamma_t are,
  // so the time-step check (which counts the tangential channel whatever the friction, for the
  // sake of friction sweeps) leaves it out: 3.5x longer steps at size ratios 2 and 5. (k_t stays
  // as configured: the law's spring reset divides by it, and any damping mode is allowed.)
  const SizeClasses sizes{p0.min_radius(), p0.max_radius(), density, 0.0, contact.friction > 0.0};
  result.limits =
      choose_time_step(contact, sizes, config.run.dt, config.run.dt_max, config.run.spring_safety);

  double mean_d = 0.0;
  for (double d : diameters)
    mean_d += d;
  mean_d /= static_cast<double>(diameters.size());
  const double target = config.pack.pressure;
  BoxServoParams servo_params;
  servo_params.pressure = target;
  const double contact_modulus = contact.k_n / mean_d;  // E* (Pa)
  servo_params.modulus = tuning.modulus_fraction * contact_modulus;
  const double wave_speed = std::sqrt(contact_modulus / density);
  const double final_edge =
      placement.box.size().x * std::cbrt(config.pack.packing_fraction_start / 0.64);
  servo_params.response_time = tuning.response_waves * final_edge / wave_speed;
  const double inertial_rate = std::sqrt(target / density) / mean_d;  // e at I = 1 (1/s)
  servo_params.fast_strain_rate = tuning.fast_inertial_number * inertial_rate;
  servo_params.approach_strain_rate = tuning.approach_inertial_number * inertial_rate;
  servo_params.fast_until_fraction = tuning.fast_until_fraction;
  servo_params.overshoot_pressure =
      std::max(2.0 * target, tuning.overshoot_strain * contact_modulus);
  servo_params.hold_time = tuning.hold_responses * servo_params.response_time;
  servo_params.false_jam_fraction = tuning.false_jam_fraction;
  servo_params.integral_responses = tuning.integral_responses;
  result.servo = servo_params;

  const double skin = Simulation::default_skin(p0);
  Simulation sim(std::move(placement.particles), contact, result.limits.dt, skin);
  BoxServo servo(sim, placement.box, servo_params);

  Fire fire;
  const double drag_time =
      tuning.drag_contact_times * std::sqrt(sphere_mass(0.5 * mean_d, density) / contact.k_n);
  const double drag_keep = drag_time > 0.0 ? 1.0 / (1.0 + sim.dt() / drag_time) : 1.0;
  RestMeasures rest;
  int resting = 0;  // successive checks at rest
  double shown_done = 0.0;
  const auto every = static_cast<std::uint64_t>(std::max(1, tuning.check_every));
  while (true) {
    for (std::uint64_t s = 0; s < every; ++s) {
      servo.update(sim);
      if (servo.phase() == ServoPhase::regulate) {
        if (tuning.fire) fire.apply(sim.particles());
        if (drag_keep < 1.0) scale_velocities(sim.particles(), drag_keep);
      }
      sim.step();
      result.peak_pressure = std::max(result.peak_pressure, servo.pressure());
      if (servo.phase() != ServoPhase::regulate) result.steps_to_regulate = sim.steps_done() + 1;
    }
    rest = rest_measures(sim, servo);
    if (servo.phase() == ServoPhase::hold && rest.unbalanced_ratio < tuning.hold_unbalanced_ratio)
      servo.release();

    if (!std::isfinite(rest.kinetic_energy))
      throw RunError(fmt::format("the compaction diverged at step {} (kinetic energy {})",
                                 sim.steps_done(), rest.kinetic_energy));
    resting = servo.phase() == ServoPhase::regulate && rest.at_rest(tuning.rest) ? resting + 1 : 0;
    const bool done = resting >= std::max(1, tuning.rest.checks);
    if (observer) {
      PackProgress progress{sim.steps_done(),
                            servo.phase(),
                            servo.box_packing_fraction(),
                            servo.pressure(),
                            servo.strain_rate(),
                            rest,
                            0.0,
                            &sim};
      // Never backwards: a false jam or a servo swing makes the estimate fall, the work done
      // does not.
      shown_done = std::max(
          shown_done,
          done ? 1.0 : fraction_done(servo, rest, tuning.rest, config.pack.packing_fraction_start));
      progress.fraction_done = shown_done;
      observer(progress);
    }
    if (done) break;
    if (sim.steps_done() >= tuning.max_steps)
      throw RunError(fmt::format(
          "the packing is not at rest after {} steps: kinetic/elastic energy {:.3g} (threshold "
          "{:g}), unbalanced force ratio {:.3g} ({:g}), pressure error {:.3g} ({:g}), phase {}",
          sim.steps_done(), rest.kinetic_ratio, tuning.rest.kinetic_ratio, rest.unbalanced_ratio,
          tuning.rest.unbalanced_ratio, rest.pressure_error, tuning.rest.pressure_tolerance,
          to_string(servo.phase())));
  }

  result.box = servo.box(sim);
  result.stress = servo.measure_stress(sim);
  result.pressure = (result.stress.x + result.stress.y + result.stress.z) / 3.0;
  result.box_packing_fraction = servo.box_packing_fraction();
  result.rest = rest;
  result.steps = sim.steps_done();
  result.pair_list_builds = sim.pairs().builds();
  result.false_jams = servo.false_jams();
  result.core = core_measures(sim.particles(), sim.pairs(), sim.pair_forces(), result.box,
                              tuning.core_margin_diameters * 2.0 * sim.particles().max_radius());
  result.core_one_diameter = core_measures(sim.particles(), sim.pairs(), sim.pair_forces(),
                                           result.box, 2.0 * sim.particles().max_radius());
  result.particles = sim.particles();
  for (std::size_t i = 0; i < result.particles.size(); ++i) {
    result.particles.set_velocity(i, {});
    result.particles.set_angular_velocity(i, {});
  }
  result.compaction_seconds = seconds_since(compaction_start);
  return result;
}

}  // namespace agglo
