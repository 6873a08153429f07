#include "trends.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "agglo/measures/peak.hpp"

namespace agglo::study {

namespace {

using Verdict = Trend::Verdict;

// Thresholds of the criteria (report.md quotes them with each verdict).
// Small granules give jagged curves (a few particles carry the platen load): the shape is judged
// on the curve averaged over a strain window, so a dip of one row is not taken for a rupture.
constexpr double kSmoothStrain = 0.01;        // centred moving average over this much strain
constexpr double kMinDrop = 0.05;             // the last kSmoothStrain ends >= 5 % below the peak
constexpr double kSuddenStrain = 0.02;        // a fall within this much strain counts as sudden ...
constexpr double kMaxSuddenFall = 0.25;       // ... when it exceeds 25 % of the peak
constexpr double kLevelFriction = 0.4;        // where the paper sees the strength level off
constexpr double kLevelTolerance = 0.1;       // the grid's value nearest 0.4 must be within this
constexpr double kMinRise = 0.10;             // sigma_p/sigma_c(0.4) >= 1.1 sigma_p/sigma_c(mu_min)
constexpr double kMaxSlopeRatio = 1.0 / 3.0;  // |slope above 0.4| <= slope below / 3
constexpr double kDoubleLow = 1.5, kDoubleHigh = 2.5;  // "nearly doubled"
constexpr double kRumpfLow = 1.0, kRumpfHigh = 3.0;    // "gives about 1–3"
constexpr double kRumpfFactor = 3.0;                   // measured within a factor 3 of Phi Z / 2

std::string pct(double v) {
  return fmt::format("{:.1f} %", 100.0 * v);
}
std::string num(double v) {
  return fmt::format("{:.4g}", v);
}

const GridPoint* find(const std::vector<GridPoint>& points, std::size_t a, std::size_t m) {
  for (const GridPoint& g : points)
    if (g.size_index == a && g.friction_index == m) return &g;
  return nullptr;
}

double mean_of(const GridPoint* g, const char* field) {
  return g && g->at(field).count > 0 ? g->at(field).mean : NAN;
}

// Indices of `values` in increasing order of value.
std::vector<std::size_t> sorted_indices(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return values[i] < values[j]; });
  return order;
}

std::size_t highest_friction(const Grid& grid) {
  return sorted_indices(grid.frictions).back();
}

struct Shape {
  double drop = 0;  // 1 - (mean of the last kSmoothStrain) / maximum of the averaged curve
  double fall = 0;  // largest fall after the maximum within kSuddenStrain, over the maximum
};

Shape shape_of(const std::vector<double>& strain, const std::vector<double>& stress) {
  const std::size_t n = stress.size();
  const double spacing = (strain.back() - strain.front()) / static_cast<double>(n - 1);
  const auto k = std::max(
      peak_half_window(n),
      static_cast<std::size_t>(std::lround(spacing > 0 ? 0.5 * kSmoothStrain / spacing : 0.0)));
  const std::vector<double> s = smooth(stress, k);
  const RowRange whole = whole_window_rows(n, k);
  const std::size_t lo = whole.lo, hi = whole.hi;
  // The maximum up to the granule's failure, by find_peak()'s rule on this wider-smoothed curve
  // (a flattened granule may harden above its strength later; drop is then negative).
  const FailureRows rows = failure_rows(strain, s, lo, hi);
  const std::size_t top = static_cast<std::size_t>(
      std::max_element(s.begin() + rows.lo, s.begin() + rows.hi) - s.begin());
  Shape shape;
  if (!(s[top] > 0)) return shape;
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (strain[i] >= strain.back() - kSmoothStrain) sum += stress[i], ++count;
  shape.drop = 1.0 - sum / count / s[top];
  for (std::size_t i = top; i < hi; ++i)
    for (std::size_t j = i + 1; j < hi && strain[j] - strain[i] <= kSuddenStrain; ++j)
      shape.fall = std::max(shape.fall, (s[i] - s[j]) / s[top]);
  return shape;
}

Trend peak_trend(const std::vector<RunRecord>& runs) {
  Trend t;
  t.id = "peak";
  t.claim =
      "The stress rises to a well-defined peak and then declines smoothly (ductile, no "
      "sudden rupture).";
  t.criterion = fmt::format(
      "every run: summary.json has peak_found (an interior maximum of the smoothed σ_zz, "
      "docs/model.md#the-peak); and, on σ_zz/σ_c averaged over a centred strain window of {}, the "
      "mean of the last {} of strain lies at least {} below the maximum, and after the maximum the "
      "curve never falls by more than {} of it within a strain of {}",
      kSmoothStrain, kSmoothStrain, pct(kMinDrop), pct(kMaxSuddenFall), kSuddenStrain);
  int checked = 0, good = 0, found = 0;
  double min_drop = INFINITY, max_fall = 0;
  std::string min_drop_run, max_fall_run;
  nlohmann::json per_run = nlohmann::json::array();
  for (const RunRecord& r : runs) {
    const bool peak_found = r.typed.peak_found;
    if (r.stress_ratio.size() < 3) continue;
    ++checked;
    found += peak_found;
    const Shape shape = shape_of(r.strain, r.stress_ratio);
    const double drop = shape.drop, fall = shape.fall;
    if (drop < min_drop) min_drop = drop, min_drop_run = r.point->name;
    if (fall > max_fall || max_fall_run.empty()) max_fall = fall, max_fall_run = r.point->name;
    good += peak_found && drop >= kMinDrop && fall <= kMaxSuddenFall;
    per_run.push_back({{"run", r.point->name},
                       {"peak_found", peak_found},
                       {"drop_after_peak", drop},
                       {"largest_sudden_fall", fall}});
  }
  if (checked == 0) {
    t.numbers.push_back("no run with a stress-strain series");
    return t;
  }
  t.verdict = good == checked ? Verdict::holds : Verdict::fails;
  t.numbers = {
      fmt::format("peak found in {} of {} runs; {} of {} meet all three conditions", found, checked,
                  good, checked),
      fmt::format("smallest drop from the peak to the end: {} ({})", pct(min_drop), min_drop_run),
      fmt::format("largest fall within a strain of {} after the peak: {} of the peak ({})",
                  kSuddenStrain, pct(max_fall), max_fall_run)};
  t.data = {{"runs_checked", checked},
            {"peaks_found", found},
            {"runs_meeting_criterion", good},
            {"per_run", per_run}};
  return t;
}

Trend friction_trend(const Grid& grid, const std::vector<GridPoint>& points) {
  Trend t;
  t.id = "friction";
  t.claim = "σ_p/σ_c rises quickly with μ and levels off above μ ≈ 0.4.";
  t.criterion = fmt::format(
      "at each size ratio, with μ_lo the smallest friction, μ_mid the grid value nearest {} "
      "(within {}) and μ_hi the largest, S = mean σ_p/σ_c: rises when S(μ_mid) >= "
      "(1 + {}) S(μ_lo); levels off when the slope above μ_mid, |S(μ_hi) - S(μ_mid)| / "
      "(μ_hi - μ_mid), is at most {:.3g} of the slope below, (S(μ_mid) - S(μ_lo)) / (μ_mid - "
      "μ_lo); holds when both hold at every size ratio",
      kLevelFriction, kLevelTolerance, kMinRise, kMaxSlopeRatio);
  const std::vector<std::size_t> order = sorted_indices(grid.frictions);
  const std::size_t lo = order.front(), hi = order.back();
  std::optional<std::size_t> mid;
  for (const std::size_t m : order) {
    const double mu = grid.frictions[m];
    if (mu <= grid.frictions[lo] || mu >= grid.frictions[hi]) continue;
    if (!mid || std::abs(mu - kLevelFriction) < std::abs(grid.frictions[*mid] - kLevelFriction))
      mid = m;
  }
  if (!mid || std::abs(grid.frictions[*mid] - kLevelFriction) > kLevelTolerance) {
    t.numbers.push_back(fmt::format(
        "the friction grid needs a value within {} of {} strictly between its smallest and "
        "largest",
        kLevelTolerance, kLevelFriction));
    return t;
  }
  const double mu_lo = grid.frictions[lo], mu_mid = grid.frictions[*mid],
               mu_hi = grid.frictions[hi];
  int checked = 0, good = 0;
  nlohmann::json per_size = nlohmann::json::array();
  for (const std::size_t a : sorted_indices(grid.size_ratios)) {
    const double s_lo = mean_of(find(points, a, lo), "peak_stress_ratio");
    const double s_mid = mean_of(find(points, a, *mid), "peak_stress_ratio");
    const double s_hi = mean_of(find(points, a, hi), "peak_stress_ratio");
    const double alpha = grid.size_ratios[a];
    if (!std::isfinite(s_lo) || !std::isfinite(s_mid) || !std::isfinite(s_hi)) {
      t.numbers.push_back(fmt::format("size ratio {}: a grid point without finished runs", alpha));
      continue;
    }
    ++checked;
    const double slope_low = (s_mid - s_lo) / (mu_mid - mu_lo);
    const double slope_high = (s_hi - s_mid) / (mu_hi - mu_mid);
    const bool rises = s_mid >= (1.0 + kMinRise) * s_lo;
    const bool levels = slope_low > 0 && std::abs(slope_high) <= kMaxSlopeRatio * slope_low;
    good += rises && levels;
    t.numbers.push_back(fmt::format(
        "size ratio {}: S({}) = {}, S({}) = {}, S({}) = {}: rise {} ({}); slopes {} below, {} "
        "above, ratio {} ({})",
        alpha, mu_lo, num(s_lo), mu_mid, num(s_mid), mu_hi, num(s_hi),
        pct(s_lo > 0 ? s_mid / s_lo - 1.0 : NAN), rises ? "rises" : "does not rise", num(slope_low),
        num(slope_high), num(slope_low != 0 ? std::abs(slope_high) / slope_low : NAN),
        levels ? "levels off" : "does not level off"));
    per_size.push_back({{"size_ratio", alpha},
                        {"S_lo", s_lo},
                        {"S_mid", s_mid},
                        {"S_hi", s_hi},
                        {"slope_below", slope_low},
                        {"slope_above", slope_high},
                        {"rises", rises},
                        {"levels_off", levels}});
  }
  if (checked > 0) t.verdict = good == checked ? Verdict::holds : Verdict::fails;
  t.data = {{"friction_lo", mu_lo},
            {"friction_mid", mu_mid},
            {"friction_hi", mu_hi},
            {"per_size_ratio", per_size}};
  return t;
}

// Means of `field` at the highest friction, by increasing size ratio (grid points with runs).
struct Series {
  std::vector<double> alpha, value;
};
Series by_size_ratio(const Grid& grid, const std::vector<GridPoint>& points, const char* field) {
  Series s;
  const std::size_t m = highest_friction(grid);
  for (const std::size_t a : sorted_indices(grid.size_ratios)) {
    const double v = mean_of(find(points, a, m), field);
    if (!std::isfinite(v)) continue;
    s.alpha.push_back(grid.size_ratios[a]);
    s.value.push_back(v);
  }
  return s;
}

// A granule has a packing fraction above 0: a summary with 0 everywhere did not measure it, and
// a verdict on it would say nothing about the physics.
bool measured(const std::vector<double>& phi) {
  return std::any_of(phi.begin(), phi.end(), [](double v) { return v > 0; });
}
constexpr const char* kPhiMissing =
    "Φ (summary.json packing_fraction) is 0 in every run: agglo-compress did not measure it, so "
    "this is not checked";

bool increasing(const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1])) return false;
  return true;
}

std::string listing(const Series& s) {
  std::string out;
  for (std::size_t i = 0; i < s.alpha.size(); ++i)
    out += fmt::format("{}{}: {}", i ? ", " : "", s.alpha[i], num(s.value[i]));
  return out;
}

Trend size_strength_trend(const Grid& grid, const std::vector<GridPoint>& points,
                          const TrendFields& f) {
  Trend t;
  t.id = "size_ratio_strength";
  const double mu = grid.frictions[highest_friction(grid)];
  t.claim = "At high μ, σ_p grows (nearly linearly) with the size ratio.";
  t.criterion = fmt::format(
      "at the highest friction of the grid (μ = {}), the mean σ_p/σ_c increases strictly "
      "from each size ratio to the next (the paper's Fig. 5a plots σ_p/σ_c; σ_p in Pa "
      "is shown too, but σ_c = γ_s/<R> itself grows with the size ratio)",
      mu);
  const Series s = by_size_ratio(grid, points, f.stress_ratio);
  const Series pa = by_size_ratio(grid, points, "peak_stress");
  if (s.alpha.size() < 2) {
    t.numbers.push_back("needs finished runs at two size ratios or more");
    return t;
  }
  t.verdict = increasing(s.value) ? Verdict::holds : Verdict::fails;
  t.numbers = {
      fmt::format("σ_p/σ_c by size ratio: {}", listing(s)),
      fmt::format("ratio largest / smallest size ratio: {}", num(s.value.back() / s.value.front())),
      fmt::format("σ_p (Pa) by size ratio: {}", listing(pa))};
  t.data = {{"friction", mu}, {"size_ratio", s.alpha}, {"peak_stress_ratio", s.value}};
  return t;
}

Trend doubling_trend(const Grid& grid, const std::vector<GridPoint>& points, const TrendFields& f) {
  Trend t;
  t.id = "size_ratio_doubling";
  const double mu = grid.frictions[highest_friction(grid)];
  t.claim = "At high μ, σ_p is nearly doubled at size ratio 5 against the monodisperse case.";
  t.criterion = fmt::format(
      "at μ = {}, mean σ_p/σ_c at size ratio 5 over that at size ratio 1 lies in "
      "[{}, {}]",
      mu, kDoubleLow, kDoubleHigh);
  const Series s = by_size_ratio(grid, points, f.stress_ratio);
  double one = NAN, five = NAN;
  for (std::size_t i = 0; i < s.alpha.size(); ++i) {
    if (s.alpha[i] == 1.0) one = s.value[i];
    if (s.alpha[i] == 5.0) five = s.value[i];
  }
  if (!std::isfinite(one) || !std::isfinite(five)) {
    t.numbers.push_back("needs finished runs at size ratios 1 and 5");
    return t;
  }
  const double ratio = five / one;
  t.verdict = ratio >= kDoubleLow && ratio <= kDoubleHigh ? Verdict::holds : Verdict::fails;
  t.numbers = {fmt::format("σ_p/σ_c: {} at size ratio 1, {} at 5: ratio {}", num(one), num(five),
                           num(ratio))};
  t.data = {{"friction", mu}, {"at_1", one}, {"at_5", five}, {"ratio", ratio}};
  return t;
}

Trend structure_trend(const Grid& grid, const std::vector<GridPoint>& points,
                      const TrendFields& f) {
  Trend t;
  t.id = "size_ratio_structure";
  const double mu = grid.frictions[highest_friction(grid)];
  t.claim = "Packing fraction Φ and wet coordination Z both increase with the size ratio.";
  t.criterion = fmt::format(
      "at μ = {} (as in Fig. 5), the means of Φ (summary packing_fraction) and of Z "
      "({}) each increase strictly from each size ratio to the next",
      mu, f.wet_coordination);
  const Series phi = by_size_ratio(grid, points, "packing_fraction");
  const Series z = by_size_ratio(grid, points, f.wet_coordination);
  if (phi.alpha.size() < 2 || z.alpha.size() < 2) {
    t.numbers.push_back("needs finished runs at two size ratios or more");
    return t;
  }
  const bool phi_up = increasing(phi.value), z_up = increasing(z.value);
  t.verdict = phi_up && z_up ? Verdict::holds : Verdict::fails;
  if (!measured(phi.value)) t.verdict = Verdict::unchecked;
  t.numbers = {
      fmt::format("Φ by size ratio: {} ({})", listing(phi),
                  phi_up ? "increasing" : "not increasing"),
      fmt::format("Z by size ratio: {} ({})", listing(z), z_up ? "increasing" : "not increasing")};
  if (!measured(phi.value)) t.numbers.push_back(kPhiMissing);
  t.data = {{"friction", mu},
            {"size_ratio", phi.alpha},
            {"packing_fraction", phi.value},
            {"wet_coordination", z.value},
            {"packing_fraction_increasing", phi_up},
            {"wet_coordination_increasing", z_up}};
  return t;
}

Trend rumpf_trend(const Grid& grid, const std::vector<GridPoint>& points, const TrendFields& f) {
  Trend t;
  t.id = "rumpf";
  t.claim = "σ_p is of the order of σ_c: the Rumpf-type estimate Φ Z / 2 gives about 1–3.";
  t.criterion = fmt::format(
      "at every grid point with finished runs and μ >= {} (frictionless granules are outside "
      "Rumpf's argument), the estimate R = Φ Z / 2 (means, Z = {}) lies in [{}, {}] and the "
      "measured mean {} lies within a factor {} of R",
      kLevelFriction, f.wet_coordination, kRumpfLow, kRumpfHigh, f.stress_ratio, kRumpfFactor);
  int checked = 0, good = 0, unmeasured = 0;
  double s_min = INFINITY, s_max = -INFINITY, r_min = INFINITY, r_max = -INFINITY;
  double q_min = INFINITY, q_max = -INFINITY;
  // measured / estimate per size ratio, in increasing size ratio: (min, max) over frictions
  std::vector<std::pair<double, double>> per_size(grid.size_ratios.size(), {INFINITY, -INFINITY});
  for (const GridPoint& g : points) {
    if (g.friction < kLevelFriction - 1e-12) continue;
    const double s = mean_of(&g, f.stress_ratio);
    const double r = mean_of(&g, "packing_fraction") * mean_of(&g, f.wet_coordination) / 2.0;
    if (!std::isfinite(s) || !std::isfinite(r)) continue;
    if (r <= 0) {
      ++unmeasured;
      continue;
    }
    ++checked;
    const double q = s / r;
    good += r >= kRumpfLow && r <= kRumpfHigh && q >= 1.0 / kRumpfFactor && q <= kRumpfFactor;
    s_min = std::min(s_min, s), s_max = std::max(s_max, s);
    r_min = std::min(r_min, r), r_max = std::max(r_max, r);
    q_min = std::min(q_min, q), q_max = std::max(q_max, q);
    auto& [lo, hi] = per_size[g.size_index];
    lo = std::min(lo, q), hi = std::max(hi, q);
  }
  if (checked == 0) {
    t.numbers.push_back(unmeasured > 0 ? kPhiMissing
                                       : fmt::format("no grid point with finished runs at μ >= {}",
                                                     kLevelFriction));
    return t;
  }
  t.verdict = good == checked ? Verdict::holds : Verdict::fails;
  t.numbers = {fmt::format("{} of {} grid points meet the criterion", good, checked),
               fmt::format("measured σ_p/σ_c from {} to {}", num(s_min), num(s_max)),
               fmt::format("Rumpf estimate Φ Z / 2 from {} to {}", num(r_min), num(r_max)),
               fmt::format("measured / estimate from {} to {}", num(q_min), num(q_max))};
  nlohmann::json by_size = nlohmann::json::array();
  for (const std::size_t a : sorted_indices(grid.size_ratios)) {
    const auto [lo, hi] = per_size[a];
    if (!(lo <= hi)) continue;
    t.numbers.push_back(fmt::format("measured / estimate at size ratio {}: {}", grid.size_ratios[a],
                                    lo == hi ? num(lo) : num(lo) + " to " + num(hi)));
    by_size.push_back({{"size_ratio", grid.size_ratios[a]}, {"min", lo}, {"max", hi}});
  }
  if (unmeasured > 0)
    t.numbers.push_back(
        fmt::format("{} grid points left out: Φ is 0 there (not measured)", unmeasured));
  t.data = {{"points_checked", checked},
            {"points_meeting_criterion", good},
            {"measured", {s_min, s_max}},
            {"estimate", {r_min, r_max}},
            {"measured_over_estimate", {q_min, q_max}},
            {"measured_over_estimate_by_size_ratio", by_size}};
  return t;
}

}  // namespace

std::vector<Trend> check_trends(const Grid& grid, const std::vector<GridPoint>& points,
                                const std::vector<RunRecord>& runs) {
  const TrendFields f;
  return {peak_trend(runs),
          friction_trend(grid, points),
          size_strength_trend(grid, points, f),
          doubling_trend(grid, points, f),
          structure_trend(grid, points, f),
          rumpf_trend(grid, points, f)};
}

std::vector<Trend> check_convention_trends(const Grid& grid, const std::vector<GridPoint>& points,
                                           const TrendFields& fields) {
  return {size_strength_trend(grid, points, fields), doubling_trend(grid, points, fields),
          structure_trend(grid, points, fields), rumpf_trend(grid, points, fields)};
}

std::vector<TrendFields> convention_fields() {
  std::vector<TrendFields> all;
  for (const char* ratio : {"peak_stress_ratio_number", "peak_stress_ratio_volume"})
    for (const char* z : {"wet_coordination", "wet_coordination_without_rattlers"})
      all.push_back({ratio, z});
  return all;
}

std::string to_string(Trend::Verdict verdict) {
  switch (verdict) {
    case Verdict::holds:
      return "holds";
    case Verdict::fails:
      return "does not hold";
    case Verdict::unchecked:
      break;
  }
  return "not checked";
}

nlohmann::json to_json(const std::vector<Trend>& trends) {
  nlohmann::json list = nlohmann::json::array();
  for (const Trend& t : trends)
    list.push_back({{"id", t.id},
                    {"claim", t.claim},
                    {"criterion", t.criterion},
                    {"verdict", to_string(t.verdict)},
                    {"numbers", t.numbers},
                    {"data", t.data}});
  return list;
}

bool well_defined_peak(const RunRecord& run) {
  if (!run.typed.peak_found) return false;
  if (run.stress_ratio.size() < 3) return false;
  const Shape shape = shape_of(run.strain, run.stress_ratio);
  return shape.drop >= kMinDrop && shape.fall <= kMaxSuddenFall;
}

}  // namespace agglo::study
