#include "agglo/measures/peak.hpp"

#include <algorithm>
#include <cmath>

namespace agglo {

std::size_t peak_half_window(std::size_t rows) {
  return std::max<std::size_t>(2, rows / 100);
}

std::vector<double> smooth(const std::vector<double>& v, std::size_t k) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    // Shrink the window symmetrically near the ends, so the average stays centred.
    const std::size_t half = std::min({k, i, v.size() - 1 - i});
    double s = 0;
    for (std::size_t j = i - half; j <= i + half; ++j)
      s += v[j];
    out[i] = s / static_cast<double>(2 * half + 1);
  }
  return out;
}

RowRange whole_window_rows(std::size_t rows, std::size_t k) {
  if (rows > 2 * k) return {k, rows - k};
  return {0, rows};
}

FailureRows failure_rows(const std::vector<double>& strain, const std::vector<double>& s,
                         std::size_t lo, std::size_t hi) {
  FailureRows rows{lo, hi, false};
  if (lo >= hi) return rows;
  const double largest = *std::max_element(s.begin() + static_cast<std::ptrdiff_t>(lo),
                                           s.begin() + static_cast<std::ptrdiff_t>(hi));
  double running = s[lo];
  std::size_t down_since = hi;  // first row of the current stretch below (1 - fall) M; hi: none
  for (std::size_t i = lo; i < hi; ++i) {
    if (s[i] > running) running = s[i];
    if (running >= 0.5 * largest && s[i] < (1.0 - kFailureFall) * running) {
      if (down_since == hi) down_since = i;
      if (strain[i] - strain[down_since] >= kFailureSpan) {
        rows.hi = i;
        rows.failed = true;
        return rows;
      }
    } else {
      down_since = hi;
    }
  }
  return rows;
}

Peak find_peak(const std::vector<double>& strain, const std::vector<double>& stress, double drop) {
  Peak peak;
  if (stress.empty() || strain.size() != stress.size()) return peak;
  const std::size_t n = stress.size();
  const std::size_t k = peak_half_window(n);
  const std::vector<double> s = smooth(stress, k);
  // Only rows with a whole window compete (at 5000 particles a real-mass run's raw last row
  // won a plateau's maximum by 1-2 % before), as in the study's shape test; and only those up to
  // the granule's failure.
  const RowRange whole = whole_window_rows(n, k);
  const FailureRows rows = failure_rows(strain, s, whole.lo, whole.hi);
  const auto top = std::max_element(s.begin() + static_cast<std::ptrdiff_t>(rows.lo),
                                    s.begin() + static_cast<std::ptrdiff_t>(rows.hi));
  peak.index = static_cast<std::size_t>(top - s.begin());
  peak.value = *top;
  peak.strain = strain[peak.index];
  const bool interior = peak.index > whole.lo && peak.index + 1 < whole.hi;
  const bool falls =
      peak.value > 0 && (rows.failed || s[whole.hi - 1] <= (1.0 - drop) * peak.value);
  peak.found = interior && falls;
  return peak;
}

}  // namespace agglo
