// agglo-extract: step 2 of the protocol (docs/model.md#granule-extraction). Cuts from a packing the
// sphere, centred at the packing's centre, that holds granule.particles whole particles (within
// 1 %), recentres it on the origin at rest, and writes granule.xyzr and granule.json into --out.
#include <chrono>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "agglo/base/errors.hpp"
#include "agglo/base/version.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/io/lammps_data.hpp"
#include "agglo/io/xyzr.hpp"
#include "agglo/measures/measure.hpp"
#include "cli.hpp"
#include "folder_lock.hpp"

using namespace agglo;

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-extract: cuts a spherical granule from a packing (docs/model.md#granule-extraction)"};
  app::CommonOptions common;
  common.out_dir = "out/granule";
  std::string input;
  cli.add_option("--input", input, "the packing (.xyzr), e.g. from agglo-pack (required)");
  std::string lammps;
  cli.add_option("--lammps", lammps,
                 "also export the granule as a LAMMPS data file (atom_style sphere) (default: "
                 "none)")
      ->type_name("FILE");
  app::add_common_options(cli, common);
  return app::run_app("extract", argc, argv, cli, [&]() -> int {
    const Config config = app::resolve_config(common);
    if (input.empty()) throw InputError("--input FILE (the packing) is required");
    const app::FolderLock lock(common.out_dir, common.quiet);
    const auto start = std::chrono::steady_clock::now();
    const ParticleStore packing = io::read_xyzr(input, config.particles.density);
    const auto count = static_cast<std::size_t>(config.granule.particles);
    const Extraction e = extract_granule(packing, count, 0.01, input);
    const GranuleMeasures m = granule_measures(e.granule);
    const Coordination z = contact_coordination(e.granule);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const nlohmann::json report = {{"app", "agglo-extract"},
                                   {"version", std::string(agglo::version())},
                                   {"input", input},
                                   {"particles", e.granule.size()},
                                   {"particles_requested", count},
                                   {"diameter", m.diameter},
                                   {"packing_fraction", m.packing_fraction},
                                   {"packing_fraction_outer", m.packing_fraction_outer},
                                   {"mean_radius", m.mean_radius},
                                   {"volume_mean_radius", m.volume_mean_radius},
                                   {"contact_coordination", z.all},
                                   {"contact_coordination_without_rattlers", z.without_rattlers},
                                   {"size_ratio_present", m.size_ratio},
                                   {"cut_radius", e.radius},
                                   {"cut_centre", {e.centre.x, e.centre.y, e.centre.z}},
                                   {"wall_seconds", seconds},
                                   {"config_toml", to_toml(config)}};
    io::write_xyzr(common.out_dir + "/granule.xyzr", e.granule);
    io::write_file_atomically(common.out_dir + "/granule.json",
                              [&](std::ostream& s) { s << report.dump(2) << "\n"; });
    if (!lammps.empty())
      io::write_lammps_data(lammps, e.granule, bounding_box(e.granule),
                            fmt::format("agglo-extract granule from {}", input));
    if (!common.quiet)
      fmt::print(
          "granule: {} particles, D = {:.4g} m (its height; cut with a sphere of radius {:.4g} "
          "m), packing fraction {:.4f} (outer {:.4f}), size ratio {:.3g}\nresults in {}/ "
          "(granule.xyzr, granule.json)\n",
          e.granule.size(), m.diameter, e.radius, m.packing_fraction, m.packing_fraction_outer,
          m.size_ratio, common.out_dir);
    return 0;
  });
}
