#include "estimate.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "agglo/experiments/impact.hpp"
#include "agglo/setup/cost_estimate.hpp"

namespace agglo::study {

namespace {

std::string duration(double seconds) {
  if (seconds < 90) return fmt::format("{:.0f} s", seconds);
  if (seconds < 5400) return fmt::format("{:.1f} min", seconds / 60);
  return fmt::format("{:.1f} h", seconds / 3600);
}

struct Row {
  std::string stage;
  double size_ratio = 1;
  int runs = 0;
  double particles = 0, steps = 0, seconds = 0;  // per run
};

}  // namespace

std::string estimate_text(const Grid& grid, const Config& config, int threads) {
  const int per_point = std::max(1, threads);
  const Throughput speed = measure_throughput(config, config.granule.particles, per_point);
  const int groups = grid.samples;  // (size ratio, sample) groups per size ratio
  const int frictions = static_cast<int>(grid.frictions.size());
  std::vector<Row> rows;
  for (double ratio : grid.size_ratios) {
    Config c = config;
    c.particles.size_ratio = ratio;
    const double pack_steps = packing_steps(c);
    rows.push_back({"pack", ratio, groups, static_cast<double>(c.pack.particles), pack_steps,
                    c.pack.particles * pack_steps / speed.dry_packing});
    // Every condition (liquid amount, variant) of a group compresses its granule at every
    // friction; a variant's time step or loading speed changes its steps.
    for (std::size_t k = 0; k < grid.conditions.size() && !grid.impacts(); ++k) {
      Config v = condition_config(config, grid, k);
      v.particles.size_ratio = ratio;
      const CompressionSteps s = compression_steps(v);
      const std::string label = grid.conditions[k].label;
      rows.push_back({label.empty() ? "compress" : "compress " + label, ratio, groups * frictions,
                      static_cast<double>(v.granule.particles), s.total(),
                      v.granule.particles * s.total() / speed.wet_compression});
    }
    // An impact at each velocity (and angle): the relaxation, then at most impact.duration_max
    // (50 D/v by default, D as the compression's estimate takes it) at real masses; the run ends
    // sooner when the granule comes to rest, so these rows are upper bounds.
    for (const double velocity : grid.impact_velocities) {
      Config v = c;
      v.compress.mass_scaling = MassScaling::none;
      const CompressionSteps s = compression_steps(v);
      const double diameter = expected_granule_diameter(v);
      const double duration =
          v.impact.duration_max.value_or(kImpactDurationMax * diameter / velocity);
      const double steps = s.relax_steps + std::ceil(duration / s.dt);
      rows.push_back({fmt::format("impact {:g} m/s, at most", velocity), ratio,
                      groups * frictions * static_cast<int>(grid.impact_angles.size()),
                      static_cast<double>(v.granule.particles), steps,
                      v.granule.particles * steps / speed.wet_compression});
    }
  }

  std::size_t width = 9;
  for (const Row& r : rows)
    width = std::max(width, r.stage.size());
  std::string out = fmt::format(
      "agglo-study --estimate: {} points; speed measured here on a jittered fcc granule of {} "
      "particles at {} thread{}: {:.2f} M particle-steps/s wet (compression), {:.2f} M dry "
      "(packing)\n",
      grid.points.size(), std::clamp(config.granule.particles, 100, 4000), per_point,
      per_point == 1 ? "" : "s", speed.wet_compression / 1e6, speed.dry_packing / 1e6);
  out += fmt::format("{:<{}} {:>10} {:>5} {:>9} {:>11} {:>16} {:>11} {:>11}\n", "stage", width,
                     "size ratio", "runs", "particles", "steps/run", "particle-steps", "time/run",
                     "time, all");
  double total = 0;
  for (const Row& r : rows) {
    const double all = r.seconds * r.runs;
    total += all;
    out += fmt::format("{:<{}} {:>10g} {:>5} {:>9.0f} {:>11.3g} {:>16.3g} {:>11} {:>11}\n", r.stage,
                       width, r.size_ratio, r.runs, r.particles, r.steps, r.particles * r.steps,
                       duration(r.seconds), duration(all));
  }
  const int jobs = std::max(1, config.study.jobs);
  out += fmt::format(
      "total: {} of {}-thread runs; about {} of wall time with {} point{} at once\n"
      "(compression: relaxation counted to compress.relax_time, its upper bound; packing: steps "
      "from agglo-pack's measured runs, docs/packing.md; the timed granule runs about 10 % "
      "slower than real ones, so the estimate errs long)\n",
      duration(total), per_point, duration(total / jobs), jobs, jobs == 1 ? "" : "s");
  // The same figure agglo-study checks before it runs anything.
  const double memory =
      jobs * std::max(memory_estimate(static_cast<std::size_t>(config.pack.particles), false),
                      memory_estimate(static_cast<std::size_t>(config.granule.particles), true));
  const MachineMemory machine = machine_memory();
  out +=
      fmt::format("memory: about {} for {} point{} at once; this machine has {} available\n",
                  memory_text(memory), jobs, jobs == 1 ? "" : "s", memory_text(machine.available));
  return out;
}

}  // namespace agglo::study
