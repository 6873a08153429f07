#include "agglo/setup/cost_estimate.hpp"
#include "agglo/laws/bridge_viscosity.hpp"
#include "agglo/laws/contact_laws.hpp"

#include <string>

#include <fstream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <omp.h>

#include <fmt/format.h>

#include "agglo/base/errors.hpp"
#include "agglo/base/random.hpp"
#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/engine/stepper.hpp"
#include "agglo/experiments/compression.hpp"
#include "agglo/experiments/lattice.hpp"

namespace agglo {

namespace {

// A sphere's number density goes as d^-3 on [d_min, d_max]; its moments in closed form.
double mean_cube(double d_min, double d_max) {
  if (d_min == d_max) return d_max * d_max * d_max;
  const double norm = 0.5 * (1.0 / (d_min * d_min) - 1.0 / (d_max * d_max));  // int d^-3
  return (d_max - d_min) / norm;                                              // int d^3 d^-3
}

// Steps of agglo-pack at the defaults, 2000 particles, seeds 1-3, measured (docs/packing.md):
// the median at size ratios 1, 2 and 5, interpolated in log(size ratio) between them.
struct MeasuredPacking {
  double size_ratio, steps;
};
constexpr MeasuredPacking kPackingSteps[] = {{1.0, 53600}, {2.0, 51300}, {5.0, 140900}};
constexpr double kPackingStepsParticles = 2000;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

double number_mean_diameter(double d_max, double size_ratio) {
  const double d_min = d_max / size_ratio;
  return 2.0 * d_min * d_max / (d_min + d_max);
}

double mean_particle_volume(double d_max, double size_ratio) {
  return std::numbers::pi / 6.0 * mean_cube(d_max / size_ratio, d_max);
}

double expected_granule_diameter(const Config& config) {
  const double solid = config.granule.particles *
                       mean_particle_volume(config.particles.d_max, config.particles.size_ratio);
  return std::cbrt(6.0 * solid / (std::numbers::pi * 0.62));
}

CompressionSteps compression_steps(const Config& config) {
  const double d_max = config.particles.d_max, ratio = config.particles.size_ratio;
  CompressionSteps out;
  const ContactParams contact = ContactParams::from(config);
  const double wall_friction = config.compress.wall_friction.value_or(contact.friction);
  const SizeClasses sizes{0.5 * d_max / ratio, 0.5 * d_max, config.particles.density,
                          wall_friction};
  out.limits =
      choose_time_step(contact, sizes, config.run.dt, config.run.dt_max, config.run.spring_safety,
                       config.compress.mass_scaling == MassScaling::damping);
  out.dt = out.limits.dt;
  out.relax_steps = std::ceil(config.compress.relax_time / out.dt);

  // Strain rate: of the inertial number through sigma_c = gamma_s / <R>
  // (docs/model.md#compression), or the platen speed over the expected diameter of the granule
  // (its packing fraction about 0.62).
  double rate = 0.0;
  if (config.compress.platen_speed) {
    rate = *config.compress.platen_speed / expected_granule_diameter(config);
  } else {
    const double mean_radius = 0.5 * number_mean_diameter(d_max, ratio);
    const double sigma_c = config.capillary.surface_tension / mean_radius;
    rate = config.compress.inertial_number /
           (2.0 * mean_radius * std::sqrt(config.particles.density / sigma_c));
  }
  out.loading_steps = std::ceil((1.0 - std::exp(-config.compress.strain_max)) / (rate * out.dt));
  return out;
}

double packing_steps(const Config& config) {
  const double ratio = std::max(1.0, config.particles.size_ratio);
  const auto& m = kPackingSteps;
  const std::size_t n = std::size(m);
  double steps = m[n - 1].steps;
  if (ratio <= m[0].size_ratio) {
    steps = m[0].steps;
  } else {
    for (std::size_t k = 0; k + 1 < n; ++k)
      if (ratio <= m[k + 1].size_ratio) {
        const double t =
            std::log(ratio / m[k].size_ratio) / std::log(m[k + 1].size_ratio / m[k].size_ratio);
        steps = std::exp((1.0 - t) * std::log(m[k].steps) + t * std::log(m[k + 1].steps));
        break;
      }
    if (ratio > m[n - 1].size_ratio)  // beyond the measurements: the last slope, a guess
      steps = m[n - 1].steps * std::pow(ratio / m[n - 1].size_ratio,
                                        std::log(m[n - 1].steps / m[n - 2].steps) /
                                            std::log(m[n - 1].size_ratio / m[n - 2].size_ratio));
  }
  // Most steps go to the relaxation at the end, which hardly grows with the box: measured at size
  // ratio 5, 141 000 steps (median) at 2000 spheres, 138 000 at 3000, 159 000 at 7000, about
  // N^0.1.
  return steps * std::pow(config.pack.particles / kPackingStepsParticles, 0.1);
}

Throughput measure_throughput(const Config& config, int particles, int threads, int steps) {
  const int previous_threads = omp_get_max_threads();
  omp_set_num_threads(std::max(1, threads));
  Throughput out;
  out.threads = std::max(1, threads);
  const int n = std::clamp(particles, 100, 4000);
  const double r = 0.5 * config.particles.d_max;
  // An fcc ball holds 0.74 of its volume: the radius that holds about n spheres.
  const double ball = r * std::cbrt(n / 0.74);
  // Jittered: an exact lattice has every gap equal, and the uniform liquid rule, which sorts
  // the gaps near its threshold, would then sort them all every step (3x slower than a random
  // granule, measured); gaps spread over about 1 % of a diameter are about as cheap as a real
  // granule's (bench/RESULTS.md).
  ParticleStore granule = fcc_ball(ball, r, -0.002, config.particles.density);
  Random jitter(1);
  for (std::size_t i = 0; i < granule.size(); ++i)
    granule.set_position(
        i,
        granule.position(i) +
            0.005 * r * Vec3{jitter.uniform(-1, 1), jitter.uniform(-1, 1), jitter.uniform(-1, 1)});
  const double particle_count = static_cast<double>(granule.size());
  const int warm_up = std::max(10, steps / 10);

  {
    Config wet = config;
    wet.particles.size_ratio = 1.0;  // the granule's own sizes set the step
    wet.run.dt.reset();
    CompressionTest test(wet, granule);
    // advance() pauses where loading begins: step on until the count is reached.
    const auto run = [&](std::uint64_t count) {
      const std::uint64_t first = test.simulation().steps_done();
      while (test.simulation().steps_done() - first < count)
        if (test.advance(count - (test.simulation().steps_done() - first))) break;
      return test.simulation().steps_done() - first;
    };
    run(static_cast<std::uint64_t>(warm_up));
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t done = run(static_cast<std::uint64_t>(steps));
    out.wet_compression = particle_count * static_cast<double>(done) / seconds_since(start);
  }
  {
    ContactParams dry = ContactParams::from(config);
    dry.friction = config.pack.friction;
    dry.laws.set(kBridgeViscosity, 0.0);  // as agglo-pack: no liquid, and the paper's springs
    dry.normal_law = law_index<NormalLaws>(LinearNormal::name);
    dry.tangential_law = law_index<TangentialLaws>(LinearTangential::name);
    Simulation sim(granule, dry, 1e-9, Simulation::default_skin(granule));
    sim.run(static_cast<std::uint64_t>(warm_up));
    const auto start = std::chrono::steady_clock::now();
    sim.run(static_cast<std::uint64_t>(steps));
    out.dry_packing = particle_count * steps / seconds_since(start);
  }
  omp_set_num_threads(previous_threads);
  return out;
}

double memory_estimate(std::size_t particles, bool wet) {
  return 10e6 + static_cast<double>(particles) * (wet ? 3e3 : 2e3);
}

MachineMemory machine_memory() {
  MachineMemory m;
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double kb = 0;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") m.available = kb * 1024.0;
    if (key == "MemTotal:") m.total = kb * 1024.0;
  }
  return m;
}

std::string memory_text(double bytes) {
  if (bytes >= 1e12) return fmt::format("{:.1f} TB", bytes / 1e12);
  if (bytes >= 1e9) return fmt::format("{:.1f} GB", bytes / 1e9);
  return fmt::format("{:.0f} MB", bytes / 1e6);
}

void check_memory(double needed, const std::string& what) {
  const MachineMemory m = machine_memory();
  if (!(m.available > 0) || needed <= m.available) return;
  throw InputError(fmt::format(
      "{} needs about {} of memory; this machine has {} available ({} in all): make the run "
      "smaller or run it on a larger machine",
      what, memory_text(needed), memory_text(m.available), memory_text(m.total)));
}

}  // namespace agglo
