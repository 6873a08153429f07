// agglo-pack: step 1 of the protocol (docs/model.md#packing). Draws pack.particles diameters
// uniform in volume fraction, places them by random sequential addition at
// pack.packing_fraction_start, compacts them isotropically with six frictionless walls under a
// pressure servo to pack.pressure (cohesion off, friction pack.friction) until at rest, and writes
// packing.xyzr and pack.json into --out. The method, its constants and thresholds:
// core/include/agglo/experiments/packing.hpp and box_servo.hpp.
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/base/version.hpp"
#include "agglo/experiments/packing.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "agglo/setup/speed_notes.hpp"
#include "cli.hpp"
#include "folder_lock.hpp"
#include "progress.hpp"

#include <omp.h>

using namespace agglo;

namespace {

nlohmann::json to_json(const Vec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json pack_report(const Config& config, const PackResult& r, int threads, double seconds) {
  const PackTuning& t = r.tuning;
  return {
      {"app", "agglo-pack"},
      {"version", std::string(agglo::version())},
      {"commit", std::string(agglo::commit())},
      {"particles", r.particles.size()},
      {"packing_fraction", number(r.core.packing_fraction)},
      {"coordination", number(r.core.coordination)},
      {"pressure", r.pressure},
      {"pressure_target", config.pack.pressure},
      {"stress", to_json(r.stress)},
      {"steps", r.steps},
      {"wall_seconds", seconds},
      {"seed", config.run.seed},
      {"threads", threads},
      {"time_split",
       {{"placement_seconds", r.placement_seconds}, {"compaction_seconds", r.compaction_seconds}}},
      {"core", r.core.to_json()},
      {"core_one_diameter", r.core_one_diameter.to_json()},
      {"core_margin", t.core_margin_diameters * 2.0 * r.particles.max_radius()},
      {"box", {{"lo", to_json(r.box.lo)}, {"hi", to_json(r.box.hi)}}},
      {"box_packing_fraction", r.box_packing_fraction},
      {"diameter_min", 2.0 * r.particles.min_radius()},
      {"diameter_max", 2.0 * r.particles.max_radius()},
      {"rest", r.rest.to_json()},
      {"rest_criteria", t.rest.to_json()},
      {"servo",
       {{"modulus", r.servo.modulus},
        {"modulus_fraction", t.modulus_fraction},
        {"response_time", r.servo.response_time},
        {"response_waves", t.response_waves},
        {"integral_responses", t.integral_responses},
        {"fast_strain_rate", r.servo.fast_strain_rate},
        {"fast_inertial_number", t.fast_inertial_number},
        {"fast_until_fraction", r.servo.fast_until_fraction},
        {"approach_strain_rate", r.servo.approach_strain_rate},
        {"approach_inertial_number", t.approach_inertial_number},
        {"overshoot_pressure", r.servo.overshoot_pressure},
        {"hold_unbalanced_ratio", t.hold_unbalanced_ratio},
        {"false_jams", r.false_jams},
        {"fire", t.fire},
        {"drag_contact_times", t.drag_contact_times}}},
      {"steps_to_regulate", r.steps_to_regulate},
      {"peak_pressure", r.peak_pressure},
      {"pair_list_builds", r.pair_list_builds},
      {"particle_steps_per_second", static_cast<double>(r.particles.size()) *
                                        static_cast<double>(r.steps) / r.compaction_seconds},
      {"stability", r.limits.to_json()},
      {"rest_rattlers",
       "the unbalanced force ratio leaves out the particles with fewer contacts (walls included) "
       "than hold a sphere in place: 4 frictionless, 2 with friction; rest.rattlers counts them"},
      {"config_toml", to_toml(config)},
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-pack: a dense packing of spheres in a box, compacted by six walls to a pressure "
      "(docs/model.md#packing); writes packing.xyzr and pack.json"};
  app::CommonOptions common;
  common.out_dir = "out/pack";
  app::add_common_options(cli, common);
  std::string lammps;
  cli.add_option("--lammps", lammps,
                 "also export the packing as a LAMMPS data file (atom_style sphere) (default: "
                 "none)")
      ->type_name("FILE");
  return app::run_app("pack", argc, argv, cli, [&] {
    const Config config = app::resolve_config(common);
    check_memory(memory_estimate(static_cast<std::size_t>(config.pack.particles), false),
                 fmt::format("pack.particles = {}", config.pack.particles));
    const app::FolderLock lock(common.out_dir, common.quiet);
    if (config.run.threads > 0) omp_set_num_threads(config.run.threads);
    const int threads = omp_get_max_threads();
    if (!common.quiet)
      fmt::print(stderr,
                 "agglo-pack: {} particles, size ratio {:g}, d_max {:.3g} µm, pressure {:g} Pa, "
                 "friction {:g}, {} threads\n",
                 config.pack.particles, config.particles.size_ratio, 1e6 * config.particles.d_max,
                 config.pack.pressure, config.pack.friction, threads);
    if (!common.quiet)
      for (const std::string& n : slow_setting_notes(config, config.pack.friction > 0, false))
        fmt::print(stderr, "agglo-pack: note: {}\n", n);

    app::Progress progress("agglo-pack", 1.0, common.quiet);
    const auto start = std::chrono::steady_clock::now();
    const PackResult r = make_packing(config, PackTuning{}, [&](const PackProgress& s) {
      progress.update(s.fraction_done,
                      fmt::format("step {} {} Φ {:.4f} P {:.3g} Pa KE/E {:.1e} F/f {:.1e}", s.steps,
                                  to_string(s.phase), s.box_packing_fraction, s.pressure,
                                  s.rest.kinetic_ratio, s.rest.unbalanced_ratio));
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const std::string out = common.out_dir;
    io::write_xyzr(out + "/packing.xyzr", r.particles);
    const nlohmann::json report = pack_report(config, r, threads, seconds);
    io::write_file_atomically(out + "/pack.json",
                              [&](std::ostream& s) { s << report.dump(2) << "\n"; });
    if (!lammps.empty())
      io::write_lammps_data(lammps, r.particles, r.box,
                            fmt::format("agglo-pack packing, seed {}", config.run.seed));
    progress.finish(fmt::format("{} steps", r.steps));
    if (!std::isfinite(r.core.packing_fraction))
      fmt::print(stderr,
                 "agglo-pack: warning: the box is not wider than 2 x {} d_max: it has no core, "
                 "so no core packing fraction or coordination (use more particles)\n",
                 r.tuning.core_margin_diameters);
    if (!common.quiet) {
      fmt::print(
          "particles {}  core packing fraction {:.4f}  core coordination {:.3f} "
          "({} core particles, {} rattlers)\n",
          r.particles.size(), r.core.packing_fraction, r.core.coordination, r.core.particles,
          r.core.rattlers);
      fmt::print(
          "pressure {:.4g} Pa (target {:g})  steps {}  dt {:.3g} s  wall {:.1f} s "
          "(placement {:.2f} s, compaction {:.1f} s)\n",
          r.pressure, config.pack.pressure, r.steps, r.limits.dt, seconds, r.placement_seconds,
          r.compaction_seconds);
      fmt::print("results in {}/ (packing.xyzr, pack.json){}\n", out,
                 lammps.empty() ? "" : fmt::format(", LAMMPS data in {}", lammps));
    }
    return 0;
  });
}
