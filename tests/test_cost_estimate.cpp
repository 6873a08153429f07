// Time to science before a run (cost_estimate.hpp): the moments of the size distribution and the
// steps of a compression against the worked numbers of docs/model.md, the packing model against its
// own measurements, and agglo-study --estimate as a user runs it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "agglo/base/errors.hpp"
#include "agglo/setup/cost_estimate.hpp"
#include "app_runner.hpp"

namespace agglo {
namespace {

namespace fs = std::filesystem;

TEST(CostEstimate, MomentsOfTheSizeDistributionAreTheWorkedNumbers) {
  // docs/model.md#worked-numbers: number-mean d 10, 6.67, 3.33 µm; mean particle volume 524,
  // 175, 34.9 µm^3.
  EXPECT_NEAR(number_mean_diameter(10e-6, 1.0), 10e-6, 1e-15);
  EXPECT_NEAR(number_mean_diameter(10e-6, 2.0), 6.667e-6, 0.001e-6);
  EXPECT_NEAR(number_mean_diameter(10e-6, 5.0), 3.333e-6, 0.001e-6);
  EXPECT_NEAR(mean_particle_volume(10e-6, 1.0), 523.6e-18, 0.1e-18);
  EXPECT_NEAR(mean_particle_volume(10e-6, 2.0), 174.5e-18, 0.1e-18);
  EXPECT_NEAR(mean_particle_volume(10e-6, 5.0), 34.91e-18, 0.01e-18);
}

TEST(CostEstimate, CompressionStepsFollowTheInertialNumberAndTheStep) {
  Config c;  // Table 1, dt "auto" (1e-9 s at size ratio 1), I = 1e-3
  c.contact.damping = "capped";
  c.compress.strain_max = 0.3;
  c.compress.relax_time = 2e-5;
  const CompressionSteps s = compression_steps(c);
  EXPECT_DOUBLE_EQ(s.dt, 1e-9);
  EXPECT_DOUBLE_EQ(s.relax_steps, 20000);
  // docs/model.md#worked-numbers: strain rate 235 /s at I = 1e-3 for size ratio 1; the platen
  // travels h0 (1 - e^-0.3).
  const double rate = (1.0 - std::exp(-0.3)) / (s.loading_steps * s.dt);
  EXPECT_NEAR(rate, 235.0, 1.0);

  // A given platen speed: the strain rate is v / D, D the diameter of granule.particles spheres
  // at a packing fraction of 0.62 (docs/model.md#worked-numbers: 5000 of 10 µm make D = 201 µm).
  c.compress.platen_speed = 0.047;
  const CompressionSteps v = compression_steps(c);
  EXPECT_NEAR((1.0 - std::exp(-0.3)) / (v.loading_steps * v.dt), 0.047 / 201e-6, 2.0);

  // Size ratio 5: the step of the capped dashpots (docs/model.md#time-step-and-stability), a strain
  // rate of 1223 /s.
  c.compress.platen_speed.reset();
  c.particles.size_ratio = 5.0;
  const CompressionSteps five = compression_steps(c);
  EXPECT_LT(five.dt, 1e-10);
  EXPECT_NEAR((1.0 - std::exp(-0.3)) / (five.loading_steps * five.dt), 1223.0, 5.0);
  EXPECT_DOUBLE_EQ(five.relax_steps, std::ceil(2e-5 / five.dt));

  // An unstable requested step is refused as the compression would refuse it.
  c.run.dt = 1e-9;
  EXPECT_THROW(compression_steps(c), InputError);
}

TEST(CostEstimate, PackingStepsInterpolateTheMeasurementsAndGrowSlowlyWithTheBox) {
  Config c;
  c.pack.particles = 2000;
  c.particles.size_ratio = 1.0;
  const double one = packing_steps(c);
  c.particles.size_ratio = 5.0;
  const double five = packing_steps(c);
  c.particles.size_ratio = 2.0;
  const double two = packing_steps(c);
  c.particles.size_ratio = 3.0;
  const double three = packing_steps(c);
  // The measurements of docs/packing.md (medians of three seeds), and between them.
  EXPECT_DOUBLE_EQ(one, 53600);
  EXPECT_DOUBLE_EQ(two, 51300);
  EXPECT_DOUBLE_EQ(five, 140900);
  EXPECT_GT(three, two);
  EXPECT_LT(three, five);
  c.pack.particles = 20000;  // ten times the particles: 10^0.1 times the steps
  EXPECT_NEAR(packing_steps(c), std::pow(10.0, 0.1) * three, 1e-9 * three);
}

TEST(CostEstimate, ThroughputIsMeasuredForBothKindsOfStep) {
  Config c;
  c.contact.damping = "capped";
  const Throughput t = measure_throughput(c, 500, 1, 50);
  EXPECT_GT(t.wet_compression, 0.0);
  EXPECT_GT(t.dry_packing, 0.0);
  EXPECT_TRUE(std::isfinite(t.wet_compression) && std::isfinite(t.dry_packing));
  EXPECT_EQ(t.threads, 1);
}

TEST(StudyApp, EstimatePrintsEveryStageAndRunsNothing) {
  const fs::path out = fs::temp_directory_path() / "agglo-test-estimate";
  fs::remove_all(out);
  const test::AppResult r =
      test::run_app("study", "--config " + std::string(AGGLO_SOURCE_DIR) +
                                 "/data/presets/quick.toml --out " + out.string() + " --estimate");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"pack               1", "compress           1", "pack               5",
                          "compress           5", "total:"})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << "\n" << r.output;
  EXPECT_NE(r.output.find("30 points"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "an estimate writes nothing";
}

}  // namespace
}  // namespace agglo
