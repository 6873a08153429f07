#include "convergence.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>

#include "agglo/io/atomic_file.hpp"
#include "gnuplot.hpp"
#include "trends.hpp"

namespace agglo::study {

namespace fs = std::filesystem;

namespace {

void write(const fs::path& path, const std::string& text) {
  io::write_file_atomically(path.string(), [&](std::ostream& s) { s << text; });
}

std::optional<double> number(const std::string& text) {
  double v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

double field(const RunRecord& r, const char* name) {
  const auto it = r.summary.find(name);
  return it != r.summary.end() && it->is_number() ? it->get<double>() : NAN;
}

const RunRecord* find_run(const ConditionStudy& c, std::size_t a, std::size_t m, int sample) {
  for (const RunRecord& r : c.runs)
    if (r.point->size_index == a && r.point->friction_index == m && r.point->sample == sample)
      return &r;
  return nullptr;
}

Stat over_runs(const ConditionStudy& c, std::size_t a, std::size_t m, const char* name) {
  std::vector<double> v;
  for (const RunRecord& r : c.runs)
    if (r.point->size_index == a && r.point->friction_index == m) v.push_back(field(r, name));
  return statistics(v);
}

// The same value in every sample (a time step, a step count) is written once.
std::string mean_std(const Stat& s, const char* format = "{:.4g}") {
  if (s.count == 0) return "–";
  const std::string mean = fmt::format(fmt::runtime(format), s.mean);
  return s.count > 1 && s.std > 0 ? fmt::format("{} ± {:.2g}", mean, s.std) : mean;
}

std::string percent(const Stat& s) {
  if (s.count == 0) return "–";
  return s.count > 1 ? fmt::format("{:+.1f} ± {:.1f} %", 100 * s.mean, 100 * s.std)
                     : fmt::format("{:+.1f} %", 100 * s.mean);
}

std::string to_string(VariantChange::Verdict v) {
  switch (v) {
    case VariantChange::Verdict::within:
      return "within scatter";
    case VariantChange::Verdict::beyond:
      return "beyond scatter";
    default:
      return "not checked";
  }
}

// The base of a condition: the condition of the same liquid amount with no variant.
std::size_t base_of(const Grid& grid, std::size_t k) {
  for (std::size_t b = 0; b < grid.conditions.size(); ++b)
    if (grid.conditions[b].liquid_index == grid.conditions[k].liquid_index &&
        grid.conditions[b].variant_index == 0)
      return b;
  return k;
}

// The settings that vary alone in some variant, with the numeric value each condition gives them.
struct Setting {
  std::string key;                      // "compress.inertial_number"
  std::vector<std::size_t> conditions;  // the base and every variant that sets only this key
  std::vector<double> values;           // the key's value under each
};

std::vector<Setting> single_settings(const Grid& grid, const std::vector<ConditionStudy>& cs) {
  std::map<std::string, Setting> by_key;
  std::vector<std::string> order;
  for (std::size_t k = 0; k < cs.size(); ++k) {
    if (cs[k].variant.empty()) continue;
    const auto overrides = variant_overrides(cs[k].variant, "study.variants");
    if (overrides.size() != 1) continue;
    const std::string& key = overrides[0].first;
    const auto value = setting_text(cs[k].config, key);
    const auto x = value ? number(*value) : std::nullopt;
    if (!x) continue;
    const std::string id = cs[k].liquid + "|" + key;
    if (!by_key.count(id)) {
      const std::size_t b = base_of(grid, k);
      const auto base_value = setting_text(cs[b].config, key);
      const auto bx = base_value ? number(*base_value) : std::nullopt;
      Setting s{key, {}, {}};
      if (bx) s.conditions.push_back(b), s.values.push_back(*bx);
      by_key[id] = s;
      order.push_back(id);
    }
    by_key[id].conditions.push_back(k);
    by_key[id].values.push_back(*x);
  }
  std::vector<Setting> out;
  for (const std::string& id : order)
    out.push_back(by_key[id]);
  return out;
}

std::string figure_name(const Setting& s, const ConditionStudy& base) {
  std::string name = "convergence_" + s.key.substr(s.key.find('.') + 1);
  if (!base.liquid.empty()) name += "_" + base.label.substr(0, base.label.find('/'));
  return name;
}

}  // namespace

VariantChange compare_to_base(const ConditionStudy& base, const ConditionStudy& variant,
                              std::size_t a, std::size_t m, const char* name) {
  VariantChange c;
  c.base = over_runs(base, a, m, name);
  c.variant = over_runs(variant, a, m, name);
  std::vector<double> changes;
  for (int sample = 0; sample < base.grid.samples; ++sample) {
    const RunRecord* b = find_run(base, a, m, sample);
    const RunRecord* v = find_run(variant, a, m, sample);
    if (b && v) changes.push_back(field(*v, name) / field(*b, name) - 1.0);
  }
  c.change = statistics(changes);
  if (c.base.count >= 2 && c.change.count >= 1 && std::isfinite(c.change.mean)) {
    c.base_scatter = c.base.std / c.base.mean;
    c.verdict = std::abs(c.change.mean) <= c.base_scatter ? VariantChange::Verdict::within
                                                          : VariantChange::Verdict::beyond;
  }
  return c;
}

ConvergenceResult write_convergence(const fs::path& out, const Config& config, const Grid& grid,
                                    const std::vector<ConditionStudy>& cs,
                                    const std::vector<FailedPoint>& failed,
                                    const std::string& gnuplot) {
  ConvergenceResult result;
  std::string md = "# Convergence study\n\n";
  md += fmt::format(
      "Every variant compresses the same granules as its base (the configuration itself: "
      "`base`), so the paired change of σ_p/σ_c on one granule is the setting's alone. {} "
      "samples a size ratio; granules of {} particles. A variant **keeps σ_p** when the mean "
      "of its paired relative change (variant / base − 1, same granule) is no larger than the "
      "base's relative sample standard deviation (sd / mean of σ_p/σ_c over its samples); "
      "with fewer than two samples the verdict is not checked. Each condition's own report, "
      "tables and figures are in its folder.\n\n",
      grid.samples, config.granule.particles);
  md += "| condition | settings |\n|---|---|\n";
  for (const ConditionStudy& c : cs)
    md += fmt::format("| `{}` | {} |\n", c.label,
                      c.variant.empty() ? "the configuration itself" : "`" + c.variant + "`");
  md += "\n";

  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t a = 0; a < grid.size_ratios.size(); ++a)
    for (std::size_t m = 0; m < grid.frictions.size(); ++m) {
      md += fmt::format("## Size ratio {}, μ = {}\n\n", grid.size_ratios[a], grid.frictions[m]);
      md +=
          "| condition | dt (s) | steps a run | s a run | σ_p/σ_c | paired change | verdict | "
          "ε_p | Φ | Z | well-defined peaks |\n"
          "|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|\n";
      for (std::size_t k = 0; k < cs.size(); ++k) {
        const ConditionStudy& c = cs[k];
        const ConditionStudy& base = cs[base_of(grid, k)];
        const VariantChange change = compare_to_base(base, c, a, m);
        int runs = 0, good = 0;
        for (const RunRecord& r : c.runs)
          if (r.point->size_index == a && r.point->friction_index == m)
            ++runs, good += well_defined_peak(r);
        const bool is_base = &base == &c;
        md += fmt::format(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} |\n", c.label,
            mean_std(over_runs(c, a, m, "dt"), "{:.3g}"),
            mean_std(over_runs(c, a, m, "steps"), "{:.3g}"),
            mean_std(over_runs(c, a, m, "wall_seconds"), "{:.3g}"), mean_std(change.variant),
            is_base ? fmt::format("(scatter {:.1f} %)", 100 * change.base_scatter)
                    : percent(change.change),
            is_base                                            ? "–"
            : change.verdict == VariantChange::Verdict::beyond ? "**beyond scatter**"
                                                               : to_string(change.verdict),
            mean_std(over_runs(c, a, m, "peak_strain"), "{:.3g}"),
            mean_std(over_runs(c, a, m, "packing_fraction"), "{:.4f}"),
            mean_std(over_runs(c, a, m, "wet_coordination"), "{:.3f}"), good, runs);
        rows.push_back({{"condition", c.label},
                        {"size_ratio", grid.size_ratios[a]},
                        {"friction", grid.frictions[m]},
                        {"runs", runs},
                        {"well_defined_peaks", good},
                        {"peak_stress_ratio", number_or_null(change.variant.mean)},
                        {"peak_stress_ratio_std", number_or_null(change.variant.std)},
                        {"paired_change", number_or_null(change.change.mean)},
                        {"paired_change_std", number_or_null(change.change.std)},
                        {"base_scatter", number_or_null(change.base_scatter)},
                        {"verdict", is_base ? "base" : to_string(change.verdict)}});
      }
      md += "\n";
    }

  // One figure per setting that some variant changes alone.
  std::string problems;
  const std::string program = gnuplot == "none" ? std::string() : app::find_program(gnuplot);
  for (const Setting& s : single_settings(grid, cs)) {
    const ConditionStudy& base = cs[s.conditions.front()];
    const std::string name = figure_name(s, base);
    std::vector<std::size_t> order(s.conditions.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t i, std::size_t j) { return s.values[i] < s.values[j]; });
    std::string data = fmt::format(
        "# sigma_p/sigma_c against {}: one block per size ratio and "
        "friction\n",
        s.key);
    std::vector<std::string> curves;
    for (std::size_t a = 0; a < grid.size_ratios.size(); ++a)
      for (std::size_t m = 0; m < grid.frictions.size(); ++m) {
        data += fmt::format("# size ratio {}, friction {}\n# {} mean std samples\n",
                            grid.size_ratios[a], grid.frictions[m], s.key);
        for (const std::size_t i : order) {
          const Stat st = over_runs(cs[s.conditions[i]], a, m, "peak_stress_ratio");
          if (st.count > 0)
            data += fmt::format("{} {} {} {}\n", s.values[i], st.mean, st.std, st.count);
        }
        data += "\n\n";
        curves.push_back(fmt::format(
            "\"{}.dat\" index {} using 1:2:3 with yerrorlines lw 2 pt 7 title \"size ratio {}{}\"",
            name, curves.size(), grid.size_ratios[a],
            grid.frictions.size() > 1 ? fmt::format(", μ {}", grid.frictions[m]) : ""));
      }
    const double lo = *std::min_element(s.values.begin(), s.values.end());
    const double hi = *std::max_element(s.values.begin(), s.values.end());
    std::string script =
        app::gnuplot_preamble("agglo-study", name, fmt::format("sigma_p/sigma_c against {}", s.key),
                              name + ".dat", 900, 600);
    script += fmt::format(
        "set xlabel \"{}\" noenhanced\nset ylabel \"σ_p/σ_c (mean ± sd over samples)\"\nset key "
        "top "
        "left\nset grid\n{}set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\nplot {}\n",
        s.key, lo > 0 && hi / lo >= 10 ? "set logscale x\n" : "", fmt::join(curves, ", \\\n     "));
    write(out / (name + ".dat"), data);
    write(out / (name + ".gp"), script);
    bool drawn = false;
    if (!program.empty()) {
      drawn = app::run_gnuplot(program, out, name, out / "gnuplot.log") == 0;
      if (!drawn) problems += (problems.empty() ? "gnuplot failed on " : ", ") + name + ".gp";
    } else if (gnuplot != "none") {
      problems = fmt::format(
          "gnuplot not found ('{}'): the convergence figures' data and scripts "
          "are written but not the PNGs",
          gnuplot);
    }
    result.drawn_any = result.drawn_any || drawn;
    md += fmt::format("![σ_p/σ_c against {}]({}.png)\n\n", s.key, name);
  }
  if (!failed.empty()) {
    md += fmt::format("## Points that failed or did not run ({})\n\n", failed.size());
    for (const FailedPoint& f : failed)
      md += fmt::format("- `{}`: {}\n", f.name, f.message);
    md += "\n";
  }
  write(out / "report.md", md);
  result.json = {{"rows", rows}, {"figure_problem", problems}};
  result.figure_problem = problems;
  return result;
}

}  // namespace agglo::study
