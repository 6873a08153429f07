// agglo-bonds: the force network of one VTK frame by size class of pair, and the Rumpf-type
// strength its bonds in tension carry (docs/model.md#bond-network): how many pairs, how many in
// tension, the force and force-times-length they carry against what touching spheres would at the
// capillary law's largest force, and each class's share of S_R / Phi. Reads the frame as
// agglo-render does; the capillary law's surface tension and prefactor kappa come from --config /
// --set.
//
//   agglo-bonds out/compress/vtk --frame 8 --config data/presets/paper.toml --out bonds.json
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include "agglo/base/errors.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/measures/bond_network.hpp"
#include "agglo/setup/config.hpp"
#include "cli.hpp"
#include "frame_files.hpp"

using namespace agglo;

namespace {

vtkDataArray* required_array(vtkFieldData* data, const char* name, int components,
                             const std::string& label) {
  vtkDataArray* a = data ? data->GetArray(name) : nullptr;
  if (!a || a->GetNumberOfComponents() != components)
    throw InputError(fmt::format("{}: no {}-component array \"{}\" (an Agglo frame has one)", label,
                                 components, name));
  return a;
}

std::vector<double> frame_radii(const render::Frame& f) {
  if (!f.particles) throw InputError(fmt::format("{}: the frame has no particles", f.label));
  vtkDataArray* r = required_array(f.particles->GetPointData(), "radius", 1, f.label);
  std::vector<double> radius(static_cast<std::size_t>(r->GetNumberOfTuples()));
  for (vtkIdType k = 0; k < r->GetNumberOfTuples(); ++k)
    radius[static_cast<std::size_t>(k)] = r->GetTuple1(k);
  return radius;
}

std::vector<NetworkPair> frame_pairs(const render::Frame& f, std::size_t particles) {
  if (!f.contacts) throw InputError(fmt::format("{}: the frame has no contacts", f.label));
  vtkCellData* cd = f.contacts->GetCellData();
  vtkDataArray* normal = required_array(cd, "normal_force", 1, f.label);
  vtkDataArray* branch = required_array(cd, "branch", 3, f.label);
  vtkCellArray* lines = f.contacts->GetLines();
  const vtkIdType m = f.contacts->GetNumberOfCells();
  if (!lines || lines->GetNumberOfCells() != m || normal->GetNumberOfTuples() != m ||
      branch->GetNumberOfTuples() != m)
    throw InputError(fmt::format("{}: the contacts' lines and arrays differ in length", f.label));
  std::vector<NetworkPair> pairs;
  pairs.reserve(static_cast<std::size_t>(m));
  vtkNew<vtkIdList> ends;
  for (vtkIdType c = 0; c < m; ++c) {
    lines->GetCellAtId(c, ends);
    if (ends->GetNumberOfIds() != 2)
      throw InputError(fmt::format("{}: contact {} is not a line of two particles", f.label, c));
    const vtkIdType i = ends->GetId(0), j = ends->GetId(1);
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= particles ||
        static_cast<std::size_t>(j) >= particles)
      throw InputError(
          fmt::format("{}: contact {} names a particle the frame does not have", f.label, c));
    double l[3];
    branch->GetTuple(c, l);
    pairs.push_back({static_cast<int>(i), static_cast<int>(j), normal->GetTuple1(c),
                     std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2])});
  }
  return pairs;
}

nlohmann::json class_json(const BondNetwork& net, const PairClass& c, double gamma) {
  const double gr = gamma * net.mean_radius;
  const double whole = net.rumpf_over_phi(net.all, gamma);
  const double part = net.rumpf_over_phi(c, gamma);
  nlohmann::json j;
  if (c.small >= 0) {
    j["small_class"] = c.small;
    j["large_class"] = c.large;
  }
  j["pairs"] = c.pairs;
  j["tensile"] = c.tensile;
  j["tension_fraction"] = c.pairs ? static_cast<double>(c.tensile) / c.pairs : 0.0;
  j["mean_tensile_force_over_gamma_r"] =
      c.tensile && gr > 0 ? c.tensile_force / c.tensile / gr : 0.0;
  j["mean_tensile_moment_over_gamma_r2"] =
      c.tensile && gr > 0 ? c.tensile_moment / c.tensile / (gr * net.mean_radius) : 0.0;
  if (c.touching_moment > 0)
    j["carried_over_touching"] = c.tensile_moment / c.touching_moment;
  else
    j["carried_over_touching"] = nullptr;
  j["compressive_moment"] = c.compressive_moment;
  j["tensile_moment"] = c.tensile_moment;
  j["rumpf_over_phi"] = part;
  j["share_of_rumpf"] = whole > 0 ? part / whole : 0.0;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{
      "agglo-bonds: the force network of a VTK frame by size class of pair, and the Rumpf-type "
      "strength of its bonds in tension"};
  std::string input, out;
  std::optional<std::size_t> frame;
  std::vector<std::string> config_files, overrides;
  int classes = 3;
  bool quiet = false;
  cli.add_option("input", input,
                 "a frame folder (its last frame), a .pvd collection or a frame .vtp file")
      ->required()
      ->type_name("FRAME_DIR|FILE");
  cli.add_option_function<std::size_t>(
         "--frame", [&](const std::size_t& k) { frame = k; },
         "which frame of the collection, from 0 (default: the last)")
      ->type_name("N");
  cli.add_option("--config", config_files,
                 "TOML configuration of the run (the same files, or an agglo-run stage's "
                 "inputs.toml), for capillary.surface_tension and "
                 "capillary.kappa; repeat to layer (default: the built-in values)")
      ->type_name("FILE");
  cli.add_option("--set", overrides, "override one key, e.g. --set capillary.surface_tension=0.05")
      ->type_name("SECTION.KEY=VALUE");
  cli.add_option("--classes", classes,
                 "size classes of equal width in log R between the smallest and largest radius, "
                 "1..8 (default: 3)")
      ->check(CLI::Range(1, 8).description(""));
  cli.add_option("--out", out, "write every figure to this JSON file (default: print only)")
      ->type_name("FILE.json");
  cli.add_flag("--quiet", quiet, "print nothing but errors (default: off)");
  return app::run_app("bonds", argc, argv, cli, [&] {
    const Config config = load_config(config_files, overrides);
    const double gamma = config.capillary.surface_tension;
    if (!(gamma > 0.0))
      throw InputError(
          "capillary.surface_tension: must be > 0 to put forces in units of gamma_s <R>");
    const render::Frame f = render::load_frame(input, frame);
    const std::vector<double> radius = frame_radii(f);
    const std::vector<NetworkPair> pairs = frame_pairs(f, radius.size());
    // The touching reference is Richefeu's largest force, kappa sqrt(R_i R_j); another bridge law
    // has its own, so the figure is left out rather than misread.
    const bool richefeu = config.capillary.law == "richefeu";
    const BondNetwork net =
        bond_network(radius, pairs, classes, richefeu ? config.capillary.kappa_value() : 0.0);

    nlohmann::json j;
    j["frame"] = f.label;
    if (f.time) j["time"] = *f.time;
    if (f.strain) j["strain"] = *f.strain;
    j["surface_tension"] = gamma;
    j["kappa"] = config.capillary.kappa_value();
    j["particles"] = net.particles;
    j["mean_radius"] = net.mean_radius;
    j["mean_radius_cubed"] = net.mean_radius_cubed;
    j["solid_volume"] = net.solid_volume;
    j["coordination"] = net.coordination();
    j["tension_fraction"] = net.tension_fraction();
    j["size_factor"] = net.size_factor();
    j["class_edges"] = net.class_edges;
    j["all"] = class_json(net, net.all, gamma);
    j["classes"] = nlohmann::json::array();
    for (const PairClass& c : net.classes)
      j["classes"].push_back(class_json(net, c, gamma));
    if (!out.empty())
      io::write_file_atomically(out, [&](std::ostream& s) { s << j.dump(2) << '\n'; });

    if (!quiet) {
      fmt::print(
          "{}{}: {} particles, <R> = {:.4g} m, Z = {:.4f}, in tension {:.4f}, "
          "g = <R>^3/<R^3> = {:.4f}, S_R/Phi = {:.4f}\n",
          f.label, f.strain ? fmt::format(" (strain {:.4f})", *f.strain) : "", net.particles,
          net.mean_radius, net.coordination(), net.tension_fraction(), net.size_factor(),
          net.rumpf_over_phi(net.all, gamma));
      fmt::print("{:>18} {:>8} {:>8} {:>10} {:>10} {:>10} {:>8}\n", "class centres, um", "pairs",
                 "tension", "<|f|>/gR", "<|f|l>/gR2", "/touching", "share");
      for (const PairClass& c : net.classes) {
        const nlohmann::json r = class_json(net, c, gamma);
        const auto range = [&](int k) {
          return fmt::format("{:.2f}",
                             1e6 * std::sqrt(net.class_edges[k] * net.class_edges[k + 1]));
        };
        fmt::print("{:>18} {:>8} {:>8.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>8.4f}\n",
                   range(c.small) + " & " + range(c.large), c.pairs,
                   r["tension_fraction"].get<double>(),
                   r["mean_tensile_force_over_gamma_r"].get<double>(),
                   r["mean_tensile_moment_over_gamma_r2"].get<double>(),
                   r["carried_over_touching"].is_null() ? std::nan("")
                                                        : r["carried_over_touching"].get<double>(),
                   r["share_of_rumpf"].get<double>());
      }
      if (!out.empty()) fmt::print("agglo-bonds: wrote {}\n", out);
    }
    return 0;
  });
}
