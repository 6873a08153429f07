#include "agglo/peak.hpp"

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

Peak find_peak(const std::vector<double>& strain, const std::vector<double>& stress, double drop) {
  Peak peak;
  if (stress.empty() || strain.size() != stress.size()) return peak;
  const std::size_t n = stress.size();
  const std::size_t k = peak_half_window(n);
  const std::vector<double> s = smooth(stress, k);
  // The rows [lo, hi) whose window is whole. Within k of either end the window shrinks, down to
  // the raw row at the last one: on a plateau those rows' larger noise would win the maximum (at
  // 5000 particles a real-mass run's last row did so by 1-2 %). They are left out, as the
  // study's shape test leaves them out; a curve shorter than a window keeps every row.
  const bool whole = n > 2 * k;
  const std::size_t lo = whole ? k : 0, hi = whole ? n - k : n;
  const auto top = std::max_element(s.begin() + static_cast<std::ptrdiff_t>(lo),
                                    s.begin() + static_cast<std::ptrdiff_t>(hi));
  peak.index = static_cast<std::size_t>(top - s.begin());
  peak.value = *top;
  peak.strain = strain[peak.index];
  const bool interior = peak.index > lo && peak.index + 1 < hi;
  const bool falls = peak.value > 0 && s[hi - 1] <= (1.0 - drop) * peak.value;
  peak.found = interior && falls;
  return peak;
}

}  // namespace agglo
