// The warnings for settings outside what docs/convergence.md showed harmless: each names its key,
// and the paper preset raises none.
#include <gtest/gtest.h>

#include "agglo/setup/config.hpp"
#include "agglo/setup/convergence_checks.hpp"
#include "agglo/setup/cost_estimate.hpp"

namespace agglo {
namespace {

const std::string kPaper = std::string(AGGLO_SOURCE_DIR) + "/data/presets/paper.toml";

std::vector<std::string> warnings(const std::vector<std::string>& overrides) {
  const Config c = load_config({kPaper}, overrides);
  return convergence_warnings(c, compression_steps(c).limits,
                              static_cast<std::size_t>(c.granule.particles));
}

bool names(const std::vector<std::string>& w, const std::string& key) {
  for (const std::string& line : w)
    if (line.find(key) != std::string::npos) return true;
  return false;
}

TEST(ConvergenceWarnings, ThePaperPresetRaisesNone) {
  for (const char* ratio : {"1", "2", "5"})
    EXPECT_TRUE(warnings({std::string("particles.size_ratio=") + ratio}).empty()) << ratio;
}

TEST(ConvergenceWarnings, EachNamesItsKey) {
  // 5e-3 kept sigma_p within the scatter on 2000-particle granules, not on the paper preset's
  // 5000-particle ones (+5 %, docs/convergence.md).
  EXPECT_TRUE(warnings({"compress.inertial_number=5e-3", "granule.particles=2000"}).empty());
  EXPECT_TRUE(names(warnings({"compress.inertial_number=5e-3"}),
                    "compress.inertial_number = 0.005 is faster than the default 0.001 on a "
                    "granule of 5000 particles"));
  EXPECT_TRUE(warnings({"compress.inertial_number=1e-3"}).empty());
  EXPECT_TRUE(
      names(warnings({"compress.inertial_number=1e-2"}), "compress.inertial_number = 0.01"));
  // A given platen speed sets no inertial number.
  EXPECT_TRUE(warnings({"compress.inertial_number=1e-2", "compress.platen_speed=0.1"}).empty());
  EXPECT_TRUE(names(warnings({"run.spring_safety=0.4", "particles.size_ratio=5"}),
                    "run.spring_safety = 0.4"));
  // A lowered cap matters where it binds: at size ratio 1 Table 1's gamma is below the cap at
  // 1, not below the cap at 0.5.
  EXPECT_TRUE(warnings({"contact.damping_ratio=1.0"}).empty());
  EXPECT_TRUE(names(warnings({"contact.damping_ratio=0.5"}), "contact.damping_ratio = 0.5"));
  EXPECT_TRUE(names(warnings({"contact.damping_ratio=0.2", "particles.size_ratio=5"}),
                    "contact.damping_ratio = 0.2"));
  EXPECT_TRUE(names(warnings({"contact.damping=capped_per_mode", "particles.size_ratio=5"}),
                    "contact.damping = \"capped_per_mode\""));
  // Size ratio 1: the damping limit is 1.30e-9 s; 0.8 x of it is 1.04e-9 s.
  EXPECT_TRUE(warnings({"run.dt=1e-9"}).empty());
  const auto w = warnings({"run.dt=1.2e-9"});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("run.dt = 1.2e-09 s is 0.93 x the damping limit"), std::string::npos) << w[0];
  // Mass scaling: silent where it was measured (2000 and the paper's 5000 particles, with spring
  // safety 0.2 too) and where it scales nothing (size ratio 1), named on larger granules at size
  // ratio 5; a hand step beyond 0.8 x the damping limit draws no damping warning then (the scaled
  // spheres keep 0.8 x theirs).
  EXPECT_TRUE(warnings({"compress.mass_scaling=damping", "particles.size_ratio=5",
                        "granule.particles=2000"})
                  .empty());
  EXPECT_TRUE(warnings({"compress.mass_scaling=damping", "particles.size_ratio=5"}).empty());
  EXPECT_TRUE(
      warnings({"compress.mass_scaling=damping", "particles.size_ratio=5", "run.spring_safety=0.2"})
          .empty());
  EXPECT_TRUE(warnings({"compress.mass_scaling=damping", "granule.particles=20000"}).empty());
  const auto scaled = warnings(
      {"compress.mass_scaling=damping", "particles.size_ratio=5", "granule.particles=20000"});
  ASSERT_EQ(scaled.size(), 1u);
  EXPECT_NE(scaled[0].find("compress.mass_scaling = \"damping\" on a granule of 20000 particles"),
            std::string::npos)
      << scaled[0];
  EXPECT_TRUE(warnings({"compress.mass_scaling=damping", "particles.size_ratio=5",
                        "granule.particles=2000", "run.dt=1.2e-10"})
                  .empty());
}

}  // namespace
}  // namespace agglo
