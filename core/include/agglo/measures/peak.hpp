#pragma once
// The peak of a stress-strain curve (docs/model.md#the-peak): the maximum of the curve smoothed by
// a centred moving average, reported only when it is a real interior maximum.
#include <cstddef>
#include <vector>

namespace agglo {

struct Peak {
  bool found = false;     // an interior maximum, with the smoothed curve falling after it
  std::size_t index = 0;  // row of the smoothed maximum
  double value = 0;       // smoothed maximum
  double strain = 0;      // strain at that row
};

// Window: the centred average over 2k+1 rows, k = max(2, rows / 100) (about 1 % of the strain
// range on each side). The maximum is taken over the rows whose window is whole (not the first
// and last k, where it would shrink to the raw rows; every row of a curve shorter than 2k+1). It
// counts as a peak when it is not the first or last of those rows and the smoothed curve's last
// whole row lies at least `drop` (default 2 %) below it; a curve still rising at the end, or a
// plateau, has no peak (found = false, index/value/strain of the maximum).
Peak find_peak(const std::vector<double>& strain, const std::vector<double>& stress,
               double drop = 0.02);

// The centred moving average used above (exposed for tests and plots).
std::vector<double> smooth(const std::vector<double>& values, std::size_t half_window);
std::size_t peak_half_window(std::size_t rows);

// The rows [lo, hi) of a curve of `rows` rows whose centred window of 2k+1 rows is whole: the
// first and last k are left out, where smooth() shrinks the window towards the raw row and a
// plateau's noisier ends would win a maximum; a curve shorter than a window keeps every row.
struct RowRange {
  std::size_t lo = 0, hi = 0;
};
RowRange whole_window_rows(std::size_t rows, std::size_t half_window);

}  // namespace agglo
