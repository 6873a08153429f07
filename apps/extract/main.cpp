// agglo-extract: step 2 of the protocol (SPEC §4.2). Cuts from the centre of a packing the
// sphere holding granule.particles whole particles, recentres it at the origin at rest, and
// writes granule.xyzr and granule.json (SPEC §4.4's measures) into --out.
#include <chrono>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/errors.hpp"
#include "agglo/extract.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/measure_granule.hpp"
#include "cli.hpp"

using namespace agglo;

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-extract: a spherical granule of granule.particles whole particles cut from the "
      "centre of a packing (SPEC §4.2); writes granule.xyzr and granule.json"};
  app::CommonOptions common;
  common.out_dir = "out/granule";
  app::add_common_options(cli, common);
  std::string input, lammps;
  // Required, but checked after the configuration, so that a bad key is reported first as in
  // every app.
  cli.add_option("--input", input, "the packing, an .xyzr file from agglo-pack (required)")
      ->type_name("FILE");
  cli.add_option("--lammps", lammps,
                 "also export the granule as a LAMMPS data file (atom_style sphere) (default: "
                 "none)")
      ->type_name("FILE");
  return app::run_app("extract", argc, argv, cli, [&] {
    const Config config = app::resolve_config(common);
    if (input.empty()) throw InputError("--input FILE is required: the packing to cut from");
    const auto start = std::chrono::steady_clock::now();
    const ParticleStore packing = io::read_xyzr(input, config.particles.density);
    const GranuleCut cut =
        cut_granule(packing, static_cast<std::size_t>(config.granule.particles), input);
    const GranuleReport m = measure_granule(cut.particles);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    nlohmann::json report = m.to_json();
    report["app"] = "agglo-extract";
    report["version"] = AGGLO_VERSION;
    report["input"] = input;
    report["packing_particles"] = packing.size();
    report["granule_particles_requested"] = config.granule.particles;
    report["cut_centre"] = {cut.centre.x, cut.centre.y, cut.centre.z};
    report["cut_radius"] = cut.radius;
    report["clearance_to_walls"] = cut.clearance;
    report["inner_radius"] = 0.5 * m.diameter - m.d_max;
    report["wall_seconds"] = seconds;
    report["config_toml"] = to_toml(config);

    const std::string out = common.out_dir;
    io::write_xyzr(out + "/granule.xyzr", cut.particles);
    io::write_file_atomically(out + "/granule.json",
                              [&](std::ostream& s) { s << report.dump(2) << "\n"; });
    if (!lammps.empty())
      io::write_lammps_data(lammps, cut.particles, bounding_box(cut.particles),
                            fmt::format("agglo-extract granule from {}", input));
    if (!common.quiet) {
      fmt::print("particles {}  diameter {:.4g} m  packing fraction {:.4f} (outer {:.4f})\n",
                 m.particles, m.diameter, m.packing_fraction, m.packing_fraction_outer);
      fmt::print(
          "mean radius {:.4g} m  size ratio present {:.3f}  clearance to the packing's "
          "walls {:.3g} m\n",
          m.mean_radius, m.size_ratio_present, cut.clearance);
      fmt::print("results in {}/ (granule.xyzr, granule.json){}\n", out,
                 lammps.empty() ? "" : fmt::format(", LAMMPS data in {}", lammps));
    }
    return 0;
  });
}
