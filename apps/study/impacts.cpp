#include "impacts.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "agglo/base/version.hpp"
#include "agglo/io/atomic_file.hpp"
#include "agglo/measures/fragments.hpp"
#include "figures.hpp"
#include "gnuplot.hpp"

namespace agglo::study {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFigure = "impact_regime";

void write(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path.string(), [&](std::ostream& s) { s << text; });
}

std::vector<double> ascending(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v;
}

double field(const RunRecord& r, const char* name) {
  const auto it = r.summary.find(name);
  return it != r.summary.end() && it->is_number() ? it->get<double>() : NAN;
}

// "0.42 ± 0.03" over n granules, "–" with none.
std::string mean_std(const Stat& s, int decimals) {
  if (s.count == 0 || !std::isfinite(s.mean)) return "–";
  return s.count > 1 ? fmt::format("{:.{}f} ± {:.{}f}", s.mean, decimals, s.std, decimals)
                     : fmt::format("{:.{}f}", s.mean, decimals);
}

// The curves: one per (size ratio, friction, angle), each its velocities ascending.
struct Curve {
  double size_ratio, friction, angle;
  std::vector<const ImpactPoint*> points;
  std::string title() const {
    return fmt::format("size ratio {:g}, μ = {:g}, {:g}°", size_ratio, friction, angle);
  }
};

std::vector<Curve> curves(const std::vector<ImpactPoint>& points) {
  std::vector<Curve> out;
  for (const ImpactPoint& p : points) {
    if (out.empty() || out.back().size_ratio != p.size_ratio || out.back().friction != p.friction ||
        out.back().angle != p.angle)
      out.push_back({p.size_ratio, p.friction, p.angle, {}});
    out.back().points.push_back(&p);
  }
  return out;
}

HalfDamage curve_half_damage(const Curve& c) {
  std::vector<double> v, d;
  for (const ImpactPoint* p : c.points)
    if (p->at("damage_ratio").count > 0) {
      v.push_back(p->velocity);
      d.push_back(p->at("damage_ratio").mean);
    }
  return damage_velocity(v, d);
}

// impact_regime.dat and .gp: damage ratio (top) and largest fragment mass fraction (bottom)
// against velocity on a log scale, one curve per (size ratio, friction, angle), the regime bands
// shaded behind the bottom panel. False if no point has a finished run.
bool write_figure(const fs::path& out, const std::vector<Curve>& all) {
  std::string data =
      "# velocity (m/s), damage ratio mean, std, largest fragment mass fraction mean, std, "
      "granules; one block per curve (gnuplot index)\n";
  std::string top, bottom;
  int block = 0;
  for (const Curve& c : all) {
    std::string rows;
    for (const ImpactPoint* p : c.points) {
      const Stat& d = p->at("damage_ratio");
      const Stat& f = p->at("largest_fragment_mass_fraction");
      if (d.count == 0) continue;
      rows +=
          fmt::format("{} {} {} {} {} {}\n", p->velocity, d.mean, d.std, f.mean, f.std, d.count);
    }
    if (rows.empty()) continue;
    data += fmt::format("# {}\n{}\n\n", c.title(), rows);
    const std::string sep = block ? ", \\\n     " : "";
    top += fmt::format("{}\"{}.dat\" index {} using 1:2:3 with yerrorlines lw 2 pt 7 title \"{}\"",
                       sep, kFigure, block, c.title());
    bottom +=
        fmt::format("{}\"{}.dat\" index {} using 1:4:5 with yerrorlines lw 2 pt 7 title \"{}\"",
                    sep, kFigure, block, c.title());
    ++block;
  }
  if (block == 0) return false;
  write(out / (std::string(kFigure) + ".dat"), data);
  std::string gp = app::gnuplot_preamble(
      "agglo-study", kFigure,
      "damage ratio and largest fragment mass fraction against impact velocity, the regimes "
      "shaded",
      std::string(kFigure) + ".dat", 900, 900);
  gp +=
      "set multiplot layout 2,1\n"
      "set logscale x\n"
      "set xlabel \"impact velocity (m/s)\"\n"
      "set key top left\n"
      "set ylabel \"damage ratio\"\n"
      "set yrange [0:1]\n"
      "plot " +
      top +
      "\n"
      "set ylabel \"largest fragment mass fraction\"\n"
      "set key bottom left\n"
      "set object 1 rect from graph 0, first 0.9 to graph 1, first 1 fc rgb \"#d9f0d3\" "
      "fs solid 0.6 noborder behind\n"
      "set object 2 rect from graph 0, first 0.5 to graph 1, first 0.9 fc rgb \"#fee8c8\" "
      "fs solid 0.6 noborder behind\n"
      "set object 3 rect from graph 0, first 0.1 to graph 1, first 0.5 fc rgb \"#fdd0a2\" "
      "fs solid 0.6 noborder behind\n"
      "set object 4 rect from graph 0, first 0 to graph 1, first 0.1 fc rgb \"#fcbba1\" "
      "fs solid 0.6 noborder behind\n"
      "set label 1 \"minor deformation\" at graph 0.98, first 0.95 right\n"
      "set label 2 \"minor fragmentation\" at graph 0.98, first 0.7 right\n"
      "set label 3 \"major fragmentation\" at graph 0.98, first 0.3 right\n"
      "set label 4 \"disintegration\" at graph 0.98, first 0.05 right\n"
      "plot " +
      bottom + "\nunset multiplot\n";
  write(out / (std::string(kFigure) + ".gp"), gp);
  return true;
}

std::string report(const Config& config, const Grid& grid, const std::vector<Curve>& all,
                   const std::vector<RunRecord>& runs, const std::vector<FailedPoint>& failed,
                   bool drawn, const std::string& figure_problem) {
  std::string r = "# Impact study\n\n";
  r += fmt::format(
      "{} points: size ratios {}, frictions {}, angles {}°, velocities {} m/s, {} granule{} a "
      "point (one packing and granule per size ratio and granule, shared by every friction, "
      "velocity and angle); {} finished, {} failed. Each granule wetted and relaxed as before a "
      "compression and thrown at a rigid wall (docs/model.md#impact-test); impact.gap = {}, "
      "impact.wall_friction = {}.\n\n",
      grid.points.size(), fmt::join(grid.size_ratios, ", "), fmt::join(grid.frictions, ", "),
      fmt::join(grid.impact_angles, ", "), fmt::join(ascending(grid.impact_velocities), ", "),
      grid.samples, grid.samples == 1 ? "" : "s", runs.size(), failed.size(),
      config.impact.gap ? fmt::format("{:g} m", *config.impact.gap) : std::string("0.5 d_max"),
      config.impact.wall_friction ? fmt::format("{:g}", *config.impact.wall_friction)
                                  : std::string("contact.friction"));
  if (drawn)
    r += fmt::format("![damage and largest fragment against velocity]({}.png)\n\n", kFigure);
  if (!figure_problem.empty()) r += fmt::format("No picture: {}\n\n", figure_problem);
  r += "## The velocity of half damage\n\n"
       "Where the mean damage ratio reaches 0.5, interpolated in log(velocity) between the two "
       "velocities that bracket it.\n\n"
       "| size ratio | μ | angle (°) | velocity of half damage (m/s) |\n|---|---|---|---|\n";
  for (const Curve& c : all) {
    const HalfDamage h = curve_half_damage(c);
    r += fmt::format("| {:g} | {:g} | {:g} | {} |\n", c.size_ratio, c.friction, c.angle,
                     h.velocity ? fmt::format("{:.3g}", *h.velocity) : h.note);
  }
  r += "\n## Every point\n\nMean ± sample standard deviation over the granules; the regime is "
       "that of the mean largest fragment mass fraction.\n\n"
       "| size ratio | μ | angle (°) | velocity (m/s) | granules | damage ratio | largest "
       "fragment | regime | capture ratio | restitution "
       "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  double worst_balance = 0;
  for (const Curve& c : all)
    for (const ImpactPoint* p : c.points) {
      const Stat& f = p->at("largest_fragment_mass_fraction");
      r += fmt::format("| {:g} | {:g} | {:g} | {:g} | {} | {} | {} | {} | {} | {} |\n",
                       p->size_ratio, p->friction, p->angle, p->velocity, p->runs,
                       mean_std(p->at("damage_ratio"), 3), mean_std(f, 3),
                       f.count ? std::string(fragmentation_regime(f.mean)) : "–",
                       mean_std(p->at("capture_ratio"), 3), mean_std(p->at("restitution"), 3));
    }
  for (const RunRecord& run : runs)
    worst_balance = std::max(worst_balance, std::abs(field(run, "energy_balance_error")));
  r += fmt::format(
      "\nLargest |energy_balance_error| of a run: {:.2g} (of the incident kinetic energy).\n",
      worst_balance);
  if (!failed.empty()) {
    r += "\n## Failed points\n\n";
    for (const FailedPoint& f : failed)
      r += fmt::format("- `{}`: {}\n", f.name, f.message);
  }
  r += "\nEvery run is a row of [study.csv](study.csv); the aggregates are in "
       "[study.json](study.json).\n";
  return r;
}

}  // namespace

std::vector<ImpactPoint> aggregate_impacts(const Grid& grid, const std::vector<RunRecord>& runs) {
  std::vector<ImpactPoint> points;
  for (const double ratio : grid.size_ratios)
    for (const double mu : grid.frictions)
      for (const double angle : grid.impact_angles)
        for (const double v : ascending(grid.impact_velocities)) {
          ImpactPoint g{ratio, mu, angle, v, 0, {}};
          std::vector<const RunRecord*> mine;
          for (const RunRecord& r : runs) {
            const Point& p = *r.point;
            if (p.size_ratio == ratio && p.friction == mu && p.impact_angle == angle &&
                p.impact_velocity == v)
              mine.push_back(&r);
          }
          g.runs = static_cast<int>(mine.size());
          for (const char* name : kImpactAggregated) {
            std::vector<double> values;
            for (const RunRecord* r : mine)
              values.push_back(field(*r, name));
            g.stats[name] = statistics(values);
          }
          points.push_back(std::move(g));
        }
  return points;
}

HalfDamage damage_velocity(const std::vector<double>& velocities, const std::vector<double>& damage,
                           double level) {
  std::vector<std::pair<double, double>> vd;
  for (std::size_t k = 0; k < velocities.size() && k < damage.size(); ++k)
    if (std::isfinite(damage[k]) && velocities[k] > 0) vd.emplace_back(velocities[k], damage[k]);
  std::sort(vd.begin(), vd.end());
  if (vd.size() < 2) return {std::nullopt, "fewer than two velocities measured"};
  if (vd.front().second >= level)
    return {std::nullopt, fmt::format("below {:g} (reached there already)", vd.front().first)};
  for (std::size_t k = 0; k + 1 < vd.size(); ++k) {
    const auto [v0, d0] = vd[k];
    const auto [v1, d1] = vd[k + 1];
    if (d0 < level && d1 >= level) {
      const double t = (level - d0) / (d1 - d0);
      return {std::exp(std::log(v0) + t * (std::log(v1) - std::log(v0))), ""};
    }
  }
  return {std::nullopt, fmt::format("above {:g} (not reached)", vd.back().first)};
}

ImpactResults write_impact_results(const fs::path& out, const Config& config, const Grid& grid,
                                   const std::vector<RunRecord>& runs,
                                   const std::vector<FailedPoint>& failed,
                                   const std::string& gnuplot) {
  ImpactResults result;
  write(out / "study.csv", study_csv(runs));
  const std::vector<ImpactPoint> points = aggregate_impacts(grid, runs);
  const std::vector<Curve> all = curves(points);

  fs::remove(out / (std::string(kFigure) + ".png"));  // never a picture of an earlier state
  std::vector<Figure> figure = {{kFigure, "", write_figure(out, all), false}};
  if (figure[0].has_data && gnuplot != "none")
    result.figure_problem = draw_figures(out, figure, gnuplot);
  result.drawn = figure[0].drawn;

  nlohmann::json list = nlohmann::json::array();
  for (const ImpactPoint& p : points) {
    nlohmann::json j = {{"size_ratio", p.size_ratio},
                        {"friction", p.friction},
                        {"impact_angle", p.angle},
                        {"impact_velocity", p.velocity},
                        {"runs", p.runs}};
    for (const char* name : kImpactAggregated) {
      const Stat& s = p.at(name);
      j[name] = {
          {"mean", number_or_null(s.mean)}, {"std", number_or_null(s.std)}, {"count", s.count}};
    }
    list.push_back(std::move(j));
  }
  nlohmann::json half = nlohmann::json::array();
  for (const Curve& c : all) {
    const HalfDamage h = curve_half_damage(c);
    half.push_back({{"size_ratio", c.size_ratio},
                    {"friction", c.friction},
                    {"impact_angle", c.angle},
                    {"velocity", h.velocity ? nlohmann::json(*h.velocity) : nullptr},
                    {"note", h.note}});
  }
  const nlohmann::json summary = {
      {"app", "agglo-study"},
      {"version", std::string(agglo::version())},
      {"commit", std::string(agglo::commit())},
      {"experiment", "impact"},
      {"grid",
       {{"size_ratio", grid.size_ratios},
        {"friction", grid.frictions},
        {"impact_velocity", grid.impact_velocities},
        {"impact_angle", grid.impact_angles},
        {"samples", grid.samples},
        {"points", grid.points.size()}}},
      {"statistics",
       "mean, sample standard deviation (n - 1; 0 for one sample) and count over the finished "
       "granules of each (size_ratio, friction, impact_angle, impact_velocity)"},
      {"points", std::move(list)},
      {"half_damage_velocity", std::move(half)},
      {"figures",
       {{"drawn", result.drawn ? nlohmann::json::array({std::string(kFigure) + ".png"})
                               : nlohmann::json::array()},
        {"problem", result.figure_problem}}},
      {"failures", failures_json(failed)}};
  write(out / "study.json", summary.dump(2) + "\n");
  write(out / "report.md",
        report(config, grid, all, runs, failed, result.drawn, result.figure_problem));
  return result;
}

}  // namespace agglo::study
