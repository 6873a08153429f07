#include "report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>

namespace agglo::study {

namespace {

std::string mean_std(const Stat& s, const char* format = "{:.4g}") {
  if (s.count == 0) return "–";
  const std::string mean = fmt::format(fmt::runtime(format), s.mean);
  return s.count > 1 ? fmt::format("{} ± {:.2g}", mean, s.std) : mean;
}

std::string table(const std::vector<GridPoint>& points) {
  std::string t =
      "| size ratio | μ | runs | σ_p/σ_c | ε_p | Φ | Z | Φ Z / 2 | σ_p (kPa) | peaks found |\n"
      "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const GridPoint& g : points) {
    const Stat& phi = g.at("packing_fraction");
    const Stat& z = g.at("wet_coordination");
    const std::string rumpf =
        phi.count > 0 && z.count > 0 ? fmt::format("{:.3g}", phi.mean * z.mean / 2.0) : "–";
    Stat kpa = g.at("peak_stress");
    kpa.mean /= 1e3;
    kpa.std /= 1e3;
    t += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} |\n", g.size_ratio,
                     g.friction, g.runs, mean_std(g.at("peak_stress_ratio")),
                     mean_std(g.at("peak_strain"), "{:.3g}"), mean_std(phi, "{:.4f}"),
                     mean_std(z, "{:.3f}"), rumpf, mean_std(kpa, "{:.3g}"), g.peaks_found, g.runs);
  }
  return t;
}

std::string parameters(const Config& c) {
  const CompressConfig& k = c.compress;
  return fmt::format(
      "granules of {} particles cut from packings of {} (pack friction {}, pressure {} Pa); "
      "d_max {} µm; compression to strain {} at {}; liquid volume ratio {} ({} mode); damping "
      "\"{}\"; time step {}; series row every {} steps; run.seed {}",
      c.granule.particles, c.pack.particles, c.pack.friction, c.pack.pressure,
      c.particles.d_max * 1e6, k.strain_max,
      k.platen_speed ? fmt::format("platen speed {} m/s", *k.platen_speed)
                     : fmt::format("inertial number {}", k.inertial_number),
      c.liquid.volume_ratio, to_string(c.liquid.mode), to_string(c.contact.damping),
      c.run.dt ? fmt::format("{} s", *c.run.dt) : fmt::format("auto (at most {} s)", c.run.dt_max),
      k.output_every, c.run.seed);
}

}  // namespace

std::string report_markdown(const ReportInput& in) {
  const Grid& grid = *in.grid;
  std::string md =
      "# Agglo study: strength of wet agglomerates against friction and size ratio\n\n";
  md += fmt::format(
      "The parameter study of SPEC §4.5 (Vo et al.): size ratios {}, frictions {}, {} "
      "sample(s) each — {} runs, {} finished, {} failed or not run. One packing and granule per "
      "(size ratio, sample), shared by every friction; each run's folder is `runs/<size "
      "ratio>/<sample>/<friction>/` (its `study_point.toml` holds its whole configuration, "
      "seed included).\n\n",
      fmt::join(grid.size_ratios, ", "), fmt::join(grid.frictions, ", "), grid.samples,
      grid.points.size(), in.runs->size(), in.failed->size());
  md += "Parameters: " + parameters(*in.config) +
        ". The resolved configuration is in "
        "`config.toml`; every run's summary is a row of `study.csv`, and `study.json` holds the "
        "aggregates below.\n\n";
  double seconds = 0;
  for (const RunRecord& r : *in.runs)
    if (const auto w = r.summary.find("wall_seconds"); w != r.summary.end() && w->is_number())
      seconds += w->get<double>();
  md += fmt::format(
      "Compression wall time summed over the finished runs (summary.json `wall_seconds`): {:.1f} "
      "min.\n\n",
      seconds / 60.0);

  md += "## Trends of SPEC §5\n\n| trend | verdict |\n|---|---|\n";
  for (const Trend& t : *in.trends)
    md += fmt::format("| {} | **{}** |\n", t.claim, to_string(t.verdict));
  md += "\n";
  for (const Trend& t : *in.trends) {
    md += fmt::format("### {} — {}\n\n", t.claim, to_string(t.verdict));
    md += fmt::format("Criterion (`{}`): {}.\n\n", t.id, t.criterion);
    for (const std::string& line : t.numbers)
      md += "- " + line + "\n";
    md += "\n";
  }

  md +=
      "## Grid points\n\nMean ± sample standard deviation over the finished samples; Φ and Z "
      "are measured when loading starts (summary.json `packing_fraction`, "
      "`wet_coordination`).\n\n";
  md += table(*in.points) + "\n";

  md += "## Figures\n\n";
  const FigureResult& f = *in.figures;
  if (f.turned_off)
    md +=
        "Figures were turned off (`--gnuplot none`); their data and gnuplot scripts are "
        "written beside this report.\n\n";
  else if (!f.problem.empty())
    md += "**Some pictures are missing**: " + f.problem + ".\n\n";
  for (const Figure& fig : f.figures) {
    md +=
        fmt::format("**{}** — data `{}.dat`, script `{}.gp`.\n\n", fig.caption, fig.name, fig.name);
    if (fig.drawn)
      md += fmt::format("![{}]({}.png)\n\n", fig.caption, fig.name);
    else if (!fig.has_data)
      md += "(no finished run to plot)\n\n";
  }

  if (!in.failed->empty()) {
    md += "## Failed points\n\n";
    for (const FailedPoint& p : *in.failed)
      md += fmt::format("- `{}`: {} (log: `runs/{}/agglo-run.log`)\n", p.name, p.message, p.name);
    md += "\n";
  }
  return md;
}

}  // namespace agglo::study
