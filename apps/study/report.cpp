#include "report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

namespace agglo::study {

nlohmann::json failures_json(const std::vector<FailedPoint>& failed) {
  nlohmann::json failures = nlohmann::json::array();
  for (const FailedPoint& f : failed)
    failures.push_back({{"run", f.name},
                        {"exit_code", f.exit_code ? nlohmann::json(*f.exit_code) : nullptr},
                        {"message", f.message}});
  return failures;
}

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
      "d_max {} µm; compression to strain {} at {}; liquid {} ({} mode); σ_c = γ_s/<R> with "
      "the {} mean radius (both are in study.csv); Z counts every liquid bond (Z without the "
      "particles with fewer than two bonds is in study.csv too); damping \"{}\"; time step {}{}; "
      "series row every {} steps; run.seed {}",
      c.granule.particles, c.pack.particles, c.pack.friction, c.pack.pressure,
      c.particles.d_max * 1e6, k.strain_max,
      k.platen_speed ? fmt::format("platen speed {} m/s", *k.platen_speed)
                     : fmt::format("inertial number {}", k.inertial_number),
      c.liquid.amount == LiquidAmount::volume_ratio
          ? fmt::format("volume ratio {}", c.liquid.volume_ratio)
          : fmt::format("set by a debonding distance of {} d_max at activation",
                        c.liquid.debonding_distance.value_or(NAN)),
      to_string(c.liquid.mode), to_string(c.measure.mean_radius), c.contact.damping,
      c.run.dt ? fmt::format("{} s", *c.run.dt) : fmt::format("auto (at most {} s)", c.run.dt_max),
      k.mass_scaling == MassScaling::damping
          ? ", the spheres whose dashpots would bind it made heavier (compress.mass_scaling = "
            "\"damping\")"
          : "",
      k.output_every, c.run.seed);
}

// The trends that the paper's open conventions can turn, under each of them side by side.
std::string conventions_section(const Grid& grid, const std::vector<GridPoint>& points) {
  const std::vector<TrendFields> all = convention_fields();
  std::vector<std::vector<Trend>> judged;
  for (const TrendFields& f : all)
    judged.push_back(check_convention_trends(grid, points, f));
  std::string md =
      "## Under each convention the paper leaves open\n\nThe same runs, σ_p/σ_c normalised by "
      "the number mean (Σr/N) or the volume mean (Σr⁴/Σr³) of the radius, and Z of all bonds or "
      "without the particles with fewer than two (docs/model.md#coordination-numbers). Under each "
      "verdict, the first numbers that decide it.\n\n| trend |";
  for (const TrendFields& f : all)
    md += fmt::format(" `{}`, `{}` |", f.stress_ratio, f.wet_coordination);
  md += "\n|---|";
  for (std::size_t c = 0; c < all.size(); ++c)
    md += "---|";
  md += "\n";
  for (std::size_t t = 0; t < judged.front().size(); ++t) {
    md += fmt::format("| {} |", judged.front()[t].claim);
    for (const auto& trends : judged) {
      const Trend& tr = trends[t];
      std::string numbers;
      for (std::size_t k = 0; k < std::min<std::size_t>(2, tr.numbers.size()); ++k)
        numbers += "<br>" + tr.numbers[k];
      md += fmt::format(" **{}**{} |", to_string(tr.verdict), numbers);
    }
    md += "\n";
  }
  return md + "\n";
}

}  // namespace

std::string report_markdown(const ReportInput& in) {
  const Grid& grid = *in.grid;
  std::string md =
      "# Agglo study: strength of wet agglomerates against friction and size ratio\n\n";
  md += fmt::format(
      "The parameter study of Vo et al. (docs/model.md#studies): size ratios {}, frictions {}, {} "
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

  md += "## The paper's trends\n\n| trend | verdict |\n|---|---|\n";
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

  md += conventions_section(grid, *in.points);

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

std::string liquid_report_markdown(const Config& config, const Grid& grid,
                                   const std::vector<LiquidStudy>& studies,
                                   const std::vector<FailedPoint>& failed) {
  std::size_t finished = 0;
  for (const LiquidStudy& l : studies)
    for (const GridPoint& g : l.points)
      finished += static_cast<std::size_t>(g.runs);
  std::string md =
      "# Agglo study: the amount of liquid and the conventions the paper leaves open\n\n";
  md += fmt::format(
      "Size ratios {}, frictions {}, {} sample(s), liquid amounts {} — {} runs, {} finished, {} "
      "failed or not run. Every amount and friction of a (size ratio, sample) shares one packing "
      "and granule (`runs/<size ratio>/<sample>/<amount>/<friction>/`). Each amount has its own "
      "report, figures and tables in its folder; `study.csv` here holds every run.\n\n",
      fmt::join(grid.size_ratios, ", "), fmt::join(grid.frictions, ", "), grid.samples,
      fmt::join(grid.liquids, ", "), grid.points.size(), finished, failed.size());
  md += "Parameters: " + parameters(config) + ".\n\n";

  md +=
      "## The runs side by side\n\nMeans ± sample standard deviations over the samples, when "
      "loading starts; σ_p/σ_c under the number and the volume mean radius; Z of all bonds and "
      "without rattlers; the liquid as a ratio to the solid volume, the rupture distance h_max at "
      "activation over d_max, and the fraction of bonds in the pendular regime (V_b ≤ 0.0595 "
      "R_min³, summary.json `liquid_pendular_fraction_at_activation`).\n\n"
      "| amount | size ratio | μ | runs | σ_p/σ_c number | σ_p/σ_c volume | Φ | Z | Z w/o "
      "rattlers | V_L / V_s | h_max / d_max | pendular |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const LiquidStudy& l : studies)
    for (const GridPoint& g : l.points)
      md += fmt::format(
          "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", l.label, g.size_ratio,
          g.friction, g.runs, mean_std(g.at("peak_stress_ratio_number")),
          mean_std(g.at("peak_stress_ratio_volume")), mean_std(g.at("packing_fraction"), "{:.4f}"),
          mean_std(g.at("wet_coordination"), "{:.3f}"),
          mean_std(g.at("wet_coordination_without_rattlers"), "{:.3f}"),
          mean_std(g.at("liquid_volume_ratio"), "{:.3g}"),
          mean_std(g.at("liquid_rupture_distance_over_d_max"), "{:.3g}"),
          mean_std(g.at("liquid_pendular_fraction_at_activation"), "{:.3f}"));
  md += "\n";

  md +=
      "## Each trend under each amount and convention\n\nRows: a trend of the paper under one "
      "mean radius (`peak_stress_ratio_number` or `_volume`) and one Z (all bonds, or "
      "`_without_rattlers`); columns: the liquid amounts. Each cell: the verdict and the first "
      "numbers that decide it. The criteria are in each amount's report.\n\n| trend | "
      "convention |";
  for (const LiquidStudy& l : studies)
    md += fmt::format(" {} |", l.label);
  md += "\n|---|---|";
  for (std::size_t k = 0; k < studies.size(); ++k)
    md += "---|";
  md += "\n";
  const std::vector<TrendFields> all = convention_fields();
  std::vector<std::vector<std::vector<Trend>>> judged(studies.size());
  for (std::size_t k = 0; k < studies.size(); ++k)
    for (const TrendFields& f : all)
      judged[k].push_back(check_convention_trends(studies[k].grid, studies[k].points, f));
  if (!studies.empty())
    for (std::size_t t = 0; t < judged[0][0].size(); ++t)
      for (std::size_t c = 0; c < all.size(); ++c) {
        md += fmt::format("| {} | {}, {} |", judged[0][c][t].claim, all[c].stress_ratio,
                          all[c].wet_coordination);
        for (std::size_t k = 0; k < studies.size(); ++k) {
          const Trend& tr = judged[k][c][t];
          std::string numbers;
          for (std::size_t n = 0; n < std::min<std::size_t>(2, tr.numbers.size()); ++n)
            numbers += "<br>" + tr.numbers[n];
          md += fmt::format(" **{}**{} |", to_string(tr.verdict), numbers);
        }
        md += "\n";
      }
  md += "\n";
  if (!failed.empty()) {
    md += "## Failed points\n\n";
    for (const FailedPoint& p : failed)
      md += fmt::format("- `{}`: {} (log: `runs/{}/agglo-run.log`)\n", p.name, p.message, p.name);
    md += "\n";
  }
  return md;
}

}  // namespace agglo::study
