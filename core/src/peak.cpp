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
  const std::size_t k = peak_half_window(stress.size());
  const std::vector<double> s = smooth(stress, k);
  const auto top = std::max_element(s.begin(), s.end());
  peak.index = static_cast<std::size_t>(top - s.begin());
  peak.value = *top;
  peak.strain = strain[peak.index];
  const bool interior = peak.index + k < s.size() && peak.index > 0;
  const bool falls = peak.value > 0 && s.back() <= (1.0 - drop) * peak.value;
  peak.found = interior && falls;
  return peak;
}

}  // namespace agglo
