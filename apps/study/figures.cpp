#include "figures.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "agglo/io/atomic_file.hpp"
#include "gnuplot.hpp"

namespace agglo::study {

namespace fs = std::filesystem;

namespace {

std::vector<std::size_t> by_value(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return values[i] < values[j]; });
  return order;
}

const GridPoint* find(const std::vector<GridPoint>& points, std::size_t a, std::size_t m) {
  for (const GridPoint& g : points)
    if (g.size_index == a && g.friction_index == m && g.runs > 0) return &g;
  return nullptr;
}

std::string preamble(const std::string& name, const std::string& what, int width, int height) {
  return app::gnuplot_preamble("agglo-study", name, what, name + ".dat", width, height);
}

void write(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path.string(), [&](std::ostream& s) { s << text; });
}

// Fig. 3: sigma_zz/sigma_c against strain, one curve per friction, one panel per size ratio (the
// paper shows size ratio 1), from the lowest-numbered finished sample of each point.
Figure fig3(const fs::path& out, const Grid& grid, const std::vector<RunRecord>& runs) {
  Figure f{"fig3_stress_strain", "", false, false};
  std::string data =
      "# sigma_zz/sigma_c (stress_ratio of series.csv) against strain; one block per size ratio "
      "and friction\n";
  const std::vector<std::size_t> order = by_value(grid.frictions);
  std::vector<std::string> panels;
  std::size_t blocks = 0;
  for (const std::size_t a : by_value(grid.size_ratios)) {
    std::vector<std::string> curves;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t m = order[k];
      const RunRecord* best = nullptr;
      for (const RunRecord& r : runs)
        if (r.point->size_index == a && r.point->friction_index == m && !r.strain.empty() &&
            (!best || r.point->sample < best->point->sample))
          best = &r;
      if (!best) continue;
      data += fmt::format("# size ratio {}, friction {} (runs/{})\n# strain stress_ratio\n",
                          grid.size_ratios[a], grid.frictions[m], best->point->name);
      for (std::size_t i = 0; i < best->strain.size(); ++i)
        data += fmt::format("{} {}\n", best->strain[i], best->stress_ratio[i]);
      data += "\n\n";
      const double frac = order.size() > 1 ? static_cast<double>(k) / (order.size() - 1) : 0.0;
      curves.push_back(fmt::format(
          "\"{}.dat\" index {} using 1:2 with lines lw 2 lc palette frac {:.3f} title \"{}\"",
          f.name, blocks++, frac, grid.frictions[m]));
    }
    if (curves.empty()) continue;
    std::string panel = fmt::format("set title \"size ratio {}\"\nplot ", grid.size_ratios[a]);
    for (std::size_t i = 0; i < curves.size(); ++i)
      panel += (i ? ", \\\n     " : "") + curves[i];
    panels.push_back(panel + "\n");
  }
  f.caption =
      "Fig. 3: σ_zz/σ_c against the strain for each friction, one panel per size ratio (one "
      "sample each: the lowest-numbered finished one)";
  write(out / (f.name + ".dat"), data);
  const int width = 300 + 600 * static_cast<int>(std::max<std::size_t>(panels.size(), 1));
  std::string script = preamble(f.name, f.caption, width, 600) +
                       "set xlabel \"vertical strain ε\"\n"
                       "set ylabel \"σ_{zz} / σ_c\"\n"
                       "set key outside right title \"μ\"\n"
                       "set autoscale xfix\n"
                       "set palette defined (0 \"#2166ac\", 1 \"#b2182b\")\n"
                       "unset colorbox\n";
  if (!panels.empty()) {
    script += fmt::format("set multiplot layout 1,{}\n", panels.size());
    for (const std::string& panel : panels)
      script += panel;
    script += "unset multiplot\n";
  }
  write(out / (f.name + ".gp"), script);
  f.has_data = !panels.empty();
  return f;
}

// The standard error of a mean over the samples, sd / sqrt(n): what the error bars of Figs. 4
// and 5 show, so that two points whose bars do not meet differ by about two of them. Zero for
// one sample.
double standard_error(const Stat& s) {
  return s.count > 1 ? s.std / std::sqrt(static_cast<double>(s.count)) : 0.0;
}

// Fig. 4: mean sigma_p/sigma_c against friction, one curve per size ratio, error bars one
// standard error over the samples.
Figure fig4(const fs::path& out, const Grid& grid, const std::vector<GridPoint>& points) {
  Figure f{"fig4_peak_vs_friction", "", false, false};
  f.caption =
      "Fig. 4: σ_p/σ_c against the friction, one curve per size ratio (mean over the "
      "samples, error bars one standard error of the mean)";
  std::string data =
      "# mean, sample standard deviation and standard error (sd / sqrt(count)) of "
      "peak_stress_ratio over the samples; one block per size ratio\n";
  std::vector<std::string> curves;
  for (const std::size_t a : by_value(grid.size_ratios)) {
    std::string block;
    for (const std::size_t m : by_value(grid.frictions))
      if (const GridPoint* g = find(points, a, m)) {
        const Stat& s = g->at("peak_stress_ratio");
        block +=
            fmt::format("{} {} {} {} {}\n", g->friction, s.mean, s.std, s.count, standard_error(s));
      }
    if (block.empty()) continue;
    data += fmt::format("# size ratio {}\n# friction mean std count standard_error\n{}\n\n",
                        grid.size_ratios[a], block);
    curves.push_back(
        fmt::format("\"{}.dat\" index {} using 1:2:5 with yerrorlines lw 2 pt 7 title \"α = {}\"",
                    f.name, curves.size(), grid.size_ratios[a]));
  }
  write(out / (f.name + ".dat"), data);
  std::string script = preamble(f.name, f.caption, 900, 650) +
                       "set xlabel \"friction coefficient μ\"\n"
                       "set ylabel \"σ_p / σ_c\"\n"
                       "set key top left\n"
                       "set yrange [0:*]\n"
                       "set offsets 0.05, 0.05, 0, 0\n";
  if (!curves.empty()) {
    script += "plot ";
    for (std::size_t i = 0; i < curves.size(); ++i)
      script += (i ? ", \\\n     " : "") + curves[i];
    script += "\n";
  }
  write(out / (f.name + ".gp"), script);
  f.has_data = !curves.empty();
  return f;
}

// Fig. 5: sigma_p/sigma_c (under the number and the volume mean radius), Phi and Z against size
// ratio at high friction, three panels: the highest friction measured at every size ratio of the
// grid, so that a grid still being filled shows its whole size-ratio curve (the highest friction
// with any point where none is whole).
Figure fig5(const fs::path& out, const Grid& grid, const std::vector<GridPoint>& points) {
  Figure f{"fig5_size_ratio", "", false, false};
  const std::vector<std::size_t> frictions = by_value(grid.frictions);
  const auto measured = [&](std::size_t m, bool every) {
    std::size_t n = 0;
    for (std::size_t a = 0; a < grid.size_ratios.size(); ++a)
      n += find(points, a, m) != nullptr;
    return every ? n == grid.size_ratios.size() : n > 0;
  };
  std::size_t m = frictions.back();
  bool chosen = false;
  for (const bool every : {true, false}) {
    for (auto it = frictions.rbegin(); it != frictions.rend() && !chosen; ++it)
      if (measured(*it, every)) m = *it, chosen = true;
  }
  const double mu = grid.frictions[m];
  f.caption = fmt::format(
      "Fig. 5: σ_p/σ_c (a; under both mean radii where the runs report both), packing "
      "fraction Φ (b) and wet coordination Z (c) against "
      "the size ratio at friction {} (mean over the samples, error bars one standard error of the "
      "mean)",
      mu);
  // Panel (a) under both mean radii where every run's summary has both (the paper does not say
  // which ⟨R⟩ normalises σ_c, and the size ratio's effect depends on it), else the study's own.
  bool both_means = true;
  for (const std::size_t a : by_value(grid.size_ratios))
    if (const GridPoint* g = find(points, a, m))
      both_means = both_means && g->at("peak_stress_ratio_number").count == g->runs &&
                   g->at("peak_stress_ratio_volume").count == g->runs;
  std::string rows;
  for (const std::size_t a : by_value(grid.size_ratios))
    if (const GridPoint* g = find(points, a, m)) {
      const Stat &s = g->at("peak_stress_ratio"), &phi = g->at("packing_fraction"),
                 &z = g->at("wet_coordination");
      rows += fmt::format("{} {} {} {} {} {} {} {}", g->size_ratio, s.mean, standard_error(s),
                          phi.mean, standard_error(phi), z.mean, standard_error(z), g->runs);
      if (both_means) {
        const Stat &number = g->at("peak_stress_ratio_number"),
                   &volume = g->at("peak_stress_ratio_volume");
        rows += fmt::format(" {} {} {} {}", number.mean, standard_error(number), volume.mean,
                            standard_error(volume));
      }
      rows += "\n";
    }
  write(
      out / (f.name + ".dat"),
      fmt::format("# friction {}: means and standard errors (sd / sqrt(runs)) over the samples\n"
                  "# size_ratio peak_stress_ratio se packing_fraction se wet_coordination se "
                  "runs{}\n{}",
                  mu, both_means ? " peak_stress_ratio_number se peak_stress_ratio_volume se" : "",
                  rows));
  std::string script = preamble(f.name, f.caption, 1500, 520) +
                       "set xlabel \"size ratio α = d_{max} / d_{min}\"\n"
                       "set offsets 0.2, 0.2, 0, 0\n";
  if (!rows.empty()) {
    const std::string data = fmt::format("\"{}.dat\"", f.name);
    script +=
        fmt::format("set multiplot layout 1,3 title \"friction μ = {}\"\n", mu) +
        "set ylabel \"σ_p / σ_c\"\nset title \"(a)\"\n" +
        (both_means
             ? "set key top left\n" +
                   fmt::format("plot {} using 1:9:10 with yerrorlines lw 2 pt 7 title "
                               "\"σ_c = γ_s / <R>, <R> = Σr / N\", \\\n     {} using "
                               "1:11:12 with yerrorlines lw 2 pt 5 title \"<R> = Σr^4 / "
                               "Σr^3\"\n",
                               data, data)
             : fmt::format("plot {} using 1:2:3 with yerrorlines lw 2 pt 7 notitle\n", data)) +
        "set ylabel \"packing fraction Φ\"\nset title \"(b)\"\n" +
        fmt::format("plot {} using 1:4:5 with yerrorlines lw 2 pt 7 notitle\n", data) +
        "set ylabel \"wet coordination Z\"\nset title \"(c)\"\n" +
        fmt::format("plot {} using 1:6:7 with yerrorlines lw 2 pt 7 notitle\n", data) +
        "unset multiplot\n";
  }
  write(out / (f.name + ".gp"), script);
  f.has_data = !rows.empty();
  return f;
}

std::string tail(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace

std::string draw_figures(const fs::path& out, std::vector<Figure>& figures,
                         const std::string& gnuplot) {
  const std::string program = app::find_program(gnuplot);
  if (program.empty())
    return fmt::format(
        "gnuplot not found ('{}'{}): the figures' data (.dat) and scripts (.gp) are written but "
        "not the PNGs; install Debian's gnuplot-nox (scripts/setup does), then rerun the same "
        "agglo-study command (finished points are not run again) or run `gnuplot <figure>.gp` "
        "in {}",
        gnuplot, gnuplot.find('/') == std::string::npos ? " on PATH" : "", out.string());
  const fs::path log = out / "gnuplot.log";
  fs::remove(log);
  std::vector<std::string> failures;
  for (Figure& f : figures) {
    if (!f.has_data) continue;
    const int code = app::run_gnuplot(program, out, f.name, log);
    if (code == 0) {
      f.drawn = true;
    } else {
      failures.push_back(code < 0
                             ? fmt::format("{}: {} could not start", f.name, program)
                             : fmt::format("{}: {} exit {}: {}", f.name, program, code, tail(log)));
    }
  }
  std::string problem;
  if (!failures.empty()) {
    problem = "gnuplot failed on ";
    for (std::size_t i = 0; i < failures.size(); ++i)
      problem += (i ? "; " : "") + failures[i];
    problem += fmt::format(" (messages in {})", log.string());
  } else if (fs::exists(log) && fs::file_size(log) == 0) {
    fs::remove(log);
  }
  return problem;
}

FigureResult make_figures(const fs::path& out, const Grid& grid,
                          const std::vector<GridPoint>& points, const std::vector<RunRecord>& runs,
                          const std::string& gnuplot) {
  FigureResult result;
  result.figures = {fig3(out, grid, runs), fig4(out, grid, points), fig5(out, grid, points)};
  for (const Figure& f : result.figures)
    fs::remove(out / (f.name + ".png"));  // never a picture of an earlier state beside new data
  if (gnuplot == "none") {
    result.turned_off = true;
    return result;
  }
  result.problem = draw_figures(out, result.figures, gnuplot);
  return result;
}

}  // namespace agglo::study
