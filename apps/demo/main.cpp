// agglo-demo: a small scene that shows the engine at work until the full pipeline exists. Spheres
// drawn from the configured size distribution are placed on a loose lattice in a box, and the six
// frictionless walls close in at compress.platen_speed until the box has shrunk by
// compress.strain_max (logarithmic strain of its edge). Writes particles.xyzr, run.json and
// summary.json into --out, and with compress.vtk_every = N > 0 VTK frames every N steps (and the
// first and last) into --out/vtk/.
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/cells.hpp"
#include "agglo/errors.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/vtk_writer.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/measure.hpp"
#include "agglo/random.hpp"
#include "agglo/size_distribution.hpp"
#include "agglo/stability.hpp"
#include "agglo/stepper.hpp"
#include "cli.hpp"
#include "progress.hpp"

#include <omp.h>

using namespace agglo;

namespace {

// Spheres on a cubic lattice loose enough for the configured start packing fraction.
ParticleStore loose_lattice(const Config& c) {
  const int n = c.pack.particles;
  const double d_max = c.particles.d_max, d_min = d_max / c.particles.size_ratio;
  Random rng(c.run.seed);
  std::vector<double> diameters(n);
  double solid = 0;
  for (double& d : diameters) {
    d = diameter_from_uniform(rng.uniform(), d_min, d_max);
    solid += std::numbers::pi / 6 * d * d * d;
  }
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n))));
  const double edge = std::cbrt(solid / c.pack.packing_fraction_start);
  const double pitch = std::max(edge / side, 1.02 * d_max);
  ParticleStore p;
  p.reserve(n);
  for (int k = 0; k < n; ++k) {
    const int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
    const double slack = 0.5 * (pitch - diameters[k]);
    const Vec3 at{pitch * (ix + 0.5) + slack * rng.uniform(-1, 1),
                  pitch * (iy + 0.5) + slack * rng.uniform(-1, 1),
                  pitch * (iz + 0.5) + slack * rng.uniform(-1, 1)};
    p.add(k, at, 0.5 * diameters[k], c.particles.density);
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"agglo-demo: compacts a small polydisperse box of spheres with six walls"};
  app::CommonOptions common;
  common.out_dir = "out/demo";
  app::add_common_options(cli, common);
  return app::run_app("demo", argc, argv, cli, [&] {
    const Config config = app::resolve_config(common);
    if (config.run.threads > 0) omp_set_num_threads(config.run.threads);
    const int threads = omp_get_max_threads();

    ParticleStore particles = loose_lattice(config);
    particles.permute(cell_order(particles, 2.0 * particles.max_radius()));
    const ContactParams contact = ContactParams::from(config);
    SizeClasses sizes{particles.min_radius(), particles.max_radius(), config.particles.density,
                      0.0};
    const StabilityLimits limits =
        choose_time_step(contact, sizes, config.run.dt, config.run.dt_max);

    // The box: its edge from the lattice, walls just outside the outermost spheres.
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < particles.size(); ++i)
      for (double v : {particles.x[i], particles.y[i], particles.z[i]}) {
        lo = std::min(lo, v - particles.radius[i]);
        hi = std::max(hi, v + particles.radius[i]);
      }
    const double edge0 = hi - lo;
    const double speed = config.compress.platen_speed.value_or(0.5);
    const double skin = Simulation::default_skin(particles);
    Simulation sim(std::move(particles), contact, limits.dt, skin);
    for (int axis = 0; axis < 3; ++axis)
      for (double side : {-1.0, 1.0}) {
        PlanarWall w;
        Vec3 n{};
        (axis == 0 ? n.x : axis == 1 ? n.y : n.z) = -side;
        const double at = side < 0 ? lo : hi;
        w.name = fmt::format("{}{}", side < 0 ? "-" : "+", "xyz"[axis]);
        w.normal = n;
        w.point = Vec3{at, at, at};
        w.velocity = speed * n;
        sim.add_wall(w);
      }

    const double travel = 0.5 * edge0 * (1.0 - std::exp(-config.compress.strain_max));
    const auto steps = static_cast<std::uint64_t>(std::ceil(travel / speed / limits.dt));
    if (!common.quiet)
      fmt::print(
          stderr,
          "agglo-demo: {} spheres, d {:.3g}..{:.3g} µm, dt {:.3g} s{}, {} steps, {} threads\n",
          sim.particles().size(), 2e6 * sim.particles().min_radius(),
          2e6 * sim.particles().max_radius(), limits.dt, limits.automatic ? " (auto)" : "", steps,
          threads);
    app::Progress progress("agglo-demo", static_cast<double>(steps), common.quiet);
    // Frames are only read from the state, so a run with them follows the same trajectory.
    const auto vtk_every = static_cast<std::uint64_t>(config.compress.vtk_every);
    std::optional<io::FrameWriter> frames;
    // Platen squares the size of the box's faces at the end: the box closes on the last frame.
    const double half_face = 0.5 * edge0 * std::exp(-config.compress.strain_max);
    if (vtk_every > 0) frames.emplace(common.out_dir + "/vtk", io::FrameWriterOptions{half_face});
    const auto write_frame = [&] {
      if (frames) frames->write(sim, {std::log(edge0 / (edge0 - 2.0 * speed * sim.time()))});
    };
    write_frame();
    const auto start = std::chrono::steady_clock::now();
    const std::uint64_t chunk = 200;
    for (std::uint64_t done = 0; done < steps;) {
      std::uint64_t now = std::min(chunk, steps - done);
      if (vtk_every > 0) now = std::min(now, vtk_every - done % vtk_every);
      sim.run(now);
      done += now;
      if (vtk_every > 0 && (done % vtk_every == 0 || done == steps)) write_frame();
      const double ke = kinetic_energy(sim.particles());
      if (!std::isfinite(ke))
        throw RunError(fmt::format("the run diverged at step {} (kinetic energy {})", done, ke));
      progress.update(static_cast<double>(done), fmt::format("KE {:.3g} J", ke));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    const double edge = edge0 - 2.0 * speed * sim.time();
    double solid = 0, pressure = 0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      solid += 4.0 / 3.0 * std::numbers::pi * std::pow(sim.particles().radius[i], 3);
    for (const PlanarWall& w : sim.walls())
      pressure += -dot(w.force, w.normal) / 6.0 / (edge * edge);
    const std::size_t contacts = contact_count(sim.pair_forces());
    const double particle_steps =
        static_cast<double>(sim.particles().size()) * static_cast<double>(steps);

    nlohmann::json summary = {
        {"particles", sim.particles().size()},
        {"steps", steps},
        {"dt", limits.dt},
        {"wall_seconds", seconds},
        {"particle_steps_per_second", particle_steps / seconds},
        {"threads", threads},
        {"packing_fraction_box", solid / (edge * edge * edge)},
        {"wall_pressure", pressure},
        {"contact_coordination",
         2.0 * static_cast<double>(contacts) / static_cast<double>(sim.particles().size())},
        {"kinetic_energy", kinetic_energy(sim.particles())},
        {"pair_list_builds", sim.pairs().builds()},
    };
    nlohmann::json run = {
        {"app", "agglo-demo"},           {"version", AGGLO_VERSION},
        {"seed", config.run.seed},       {"threads", threads},
        {"stability", limits.to_json()}, {"config_toml", to_toml(config)},
        {"wall_seconds", seconds},
    };
    const std::string out = common.out_dir;
    io::write_xyzr(out + "/particles.xyzr", sim.particles());
    io::write_file_atomically(out + "/run.json",
                              [&](std::ostream& s) { s << run.dump(2) << "\n"; });
    io::write_file_atomically(out + "/summary.json",
                              [&](std::ostream& s) { s << summary.dump(2) << "\n"; });
    progress.finish(fmt::format("{:.3g} particle-steps/s", particle_steps / seconds));
    if (!common.quiet) {
      fmt::print("packing fraction {:.4f}, wall pressure {:.4g} Pa, contact coordination {:.3f}\n",
                 summary["packing_fraction_box"].get<double>(), pressure,
                 summary["contact_coordination"].get<double>());
      fmt::print("results in {}/ (particles.xyzr, run.json, summary.json{})\n", out,
                 frames ? fmt::format(", vtk/ with {} frames", frames->frames()) : "");
    }
    return 0;
  });
}
