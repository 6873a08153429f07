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
// and last k, where it would shrink to the raw rows; every row of a curve shorter than 2k+1) up to
// the granule's failure (failure_rows()). It counts as a peak when it is not the first of those
// rows and the curve falls after it: the granule failed, or the smoothed curve's last whole row
// lies at least `drop` (default 2 %) below the maximum; a curve still rising at the end, or a
// plateau, has no peak (found = false, index/value/strain of the maximum).
Peak find_peak(const std::vector<double>& strain, const std::vector<double>& stress,
               double drop = 0.02);

// The failure of a granule on its smoothed stress-strain curve: once the running maximum M is at
// least half the curve's largest value, the curve stays more than kFailureFall below M for a
// strain of kFailureSpan. The serrations of a wet granule's rise recover within a few hundredths of
// strain (frictionless granules fall 20-35 % and climb back); a granule that has failed stays down
// for tenths, until, flattened between the platens, it may harden above its strength (at strains
// past 0.4). The peak is then the failure's M, not the later maximum. (The half keeps the
// platens' first touch out, a spike before the granule loads; a granule hardening to more than
// twice its failure stress would have its failure missed. Measured so far: 1.13-1.14 times.)
inline constexpr double kFailureFall = 0.1;
inline constexpr double kFailureSpan = 0.1;

// The rows of `whole` (whole_window_rows()) up to the granule's failure: [lo, the row at which the
// curve has stayed down for kFailureSpan), or all of them when it never has (failed = false).
struct FailureRows {
  std::size_t lo = 0, hi = 0;
  bool failed = false;
};
FailureRows failure_rows(const std::vector<double>& strain, const std::vector<double>& smoothed,
                         std::size_t lo, std::size_t hi);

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
