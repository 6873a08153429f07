// The experiment in small (docs/model.md, docs/reproduction.md; issue "compression"): a
// 400-particle granule cut from a real packing, wetted with Table 1's liquid and crushed at
// mu = 0.5, rises to a peak and then declines; the same granule dry, crushed the same way, carries
// far less stress at the same strain. Both facts are the paper's, not numbers fitted here: cohesion
// is what gives the granule its strength, of the order of sigma_c (docs/reproduction.md: Rumpf's
// Phi Z / 2 gives about 1-3).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "agglo/experiments/compression.hpp"
#include "agglo/experiments/granule.hpp"
#include "agglo/experiments/packing.hpp"
#include "agglo/measures/peak.hpp"

namespace agglo {
namespace {

// Table 1's physics (the paper preset's values), small sizes and a 5x faster load: the quick
// preset's rate, at which its measured peaks sit within 8 % of the quasi-static ones. The same
// sizes under sanitizers: a granule of 200 is too small for its decline to clear the 5 % margin
// every time (it missed by 0.5 % once), and the claim is the paper's, not the test's to bend.
std::size_t granule_particles() {
  return 400;
}

Config experiment_config() {
  Config c;
  c.particles.size_ratio = 1.0;
  c.contact.friction = 0.5;
  c.contact.damping = "capped";
  c.capillary.kappa = 0.45;
  c.pack.particles = 2000;
  c.granule.particles = static_cast<int>(granule_particles());
  c.compress.inertial_number = 5e-3;
  c.compress.strain_max = 0.3;
  c.compress.output_every = 500;
  c.run.dt = std::nullopt;
  c.run.seed = 11;
  return c;
}

std::vector<SeriesRow> crush(const Config& c, const ParticleStore& granule) {
  CompressionTest t(c, granule);
  while (!t.advance(1000000)) {
  }
  return t.series();
}

// The stress ratio of the row whose strain is nearest `strain`, averaged over the rows within
// +-0.01 of it (single rows of a 400-particle granule are noisy).
double stress_ratio_near(const std::vector<SeriesRow>& rows, double strain) {
  double sum = 0;
  int n = 0;
  for (const SeriesRow& r : rows)
    if (std::abs(r.strain - strain) <= 0.01) {
      sum += r.stress_ratio;
      ++n;
    }
  return n > 0 ? sum / n : NAN;
}

TEST(WetGranule, PeaksThenDeclinesAndDryCarriesFarLess) {
  const Config wet = experiment_config();
  const PackResult pack = make_packing(wet);
  const std::size_t count = granule_particles();
  const Extraction cut = extract_granule(pack.particles, count, 0.01, "the test packing");
  ASSERT_NEAR(static_cast<double>(cut.granule.size()), static_cast<double>(count), 0.01 * count);

  const std::vector<SeriesRow> wet_rows = crush(wet, cut.granule);
  std::vector<double> strain, stress;
  for (const SeriesRow& r : wet_rows) {
    strain.push_back(r.strain);
    stress.push_back(r.stress_ratio);
  }
  const Peak peak = find_peak(strain, stress);
  ASSERT_TRUE(peak.found) << "the wet granule's stress should rise to a peak and fall after it";
  const double peak_strain = strain[peak.index];
  EXPECT_GT(peak_strain, 0.02);
  EXPECT_LT(peak_strain, 0.28);
  // Of the order of sigma_c (docs/reproduction.md).
  EXPECT_GT(peak.value, 0.3);
  EXPECT_LT(peak.value, 3.0);
  // A decline, not a plateau: the last tenth of the loading sits clearly below the peak.
  const double end = stress_ratio_near(wet_rows, wet_rows.back().strain - 0.01);
  EXPECT_LT(end, 0.95 * peak.value) << "peak " << peak.value << " at strain " << peak_strain;

  Config dry = wet;
  dry.liquid.volume_ratio = 0.0;
  const std::vector<SeriesRow> dry_rows = crush(dry, cut.granule);
  ASSERT_EQ(dry_rows.back().bonds, 0u) << "no liquid, no bonds";
  // sigma_c is gamma_s / <R> in both runs, so the ratios compare the stresses themselves.
  const double wet_at_peak = stress_ratio_near(wet_rows, peak_strain);
  const double dry_at_peak = stress_ratio_near(dry_rows, peak_strain);
  ASSERT_GT(wet_at_peak, 0.0);
  EXPECT_LT(dry_at_peak, 0.2 * wet_at_peak)
      << "dry " << dry_at_peak << " against wet " << wet_at_peak << " at strain " << peak_strain;
}

}  // namespace
}  // namespace agglo
