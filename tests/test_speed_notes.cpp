// The note a run prints when a setting makes it take many times the steps of the default
// (setup/speed_notes.hpp): "viscous" dashpots at size ratio 5 under dt = "auto", and no note where
// the step is the same or the user chose it.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "agglo/engine/contact_params.hpp"
#include "agglo/engine/stability.hpp"
#include "agglo/setup/config.hpp"
#include "agglo/setup/speed_notes.hpp"

namespace agglo {
namespace {

Config with(const std::string& damping, double size_ratio) {
  Config c;
  c.contact.damping = damping;
  c.particles.size_ratio = size_ratio;
  return c;
}

double auto_step(const Config& c, bool tangential) {
  const double d_max = c.particles.d_max;
  const SizeClasses sizes{0.5 * d_max / c.particles.size_ratio, 0.5 * d_max, c.particles.density,
                          0.0, tangential};
  return choose_time_step(ContactParams::from(c), sizes, std::nullopt, c.run.dt_max,
                          c.run.spring_safety)
      .dt;
}

TEST(SpeedNotes, ViscousDashpotsAtSizeRatioFiveSayByHowMuch) {
  const Config viscous = with("viscous", 5.0);
  const auto notes = slow_setting_notes(viscous, true, false);
  ASSERT_EQ(notes.size(), 1u);
  const std::string& n = notes[0];
  EXPECT_NE(n.find("contact.damping = \"viscous\""), std::string::npos) << n;
  // The two steps it names are those of the stability check under each mode.
  const double slow = auto_step(viscous, true), fast = auto_step(with("capped", 5.0), true);
  ASSERT_GT(fast, kSlowStepRatio * slow);
  char expected[64];
  std::snprintf(expected, sizeof expected, "%.1f x below", fast / slow);
  EXPECT_NE(n.find(expected), std::string::npos) << n << "\nwanted: " << expected;
  // A frictionless packing leaves the tangential dashpot out, and still gets its note.
  EXPECT_EQ(slow_setting_notes(viscous, false, false).size(), 1u);
}

TEST(SpeedNotes, NoNoteWhereTheStepIsTheSameOrChosen) {
  EXPECT_TRUE(slow_setting_notes(with("capped", 5.0), true, false).empty());
  // Size ratio 1 with Table 1: gamma within critical, the same step.
  EXPECT_DOUBLE_EQ(auto_step(with("viscous", 1.0), true), auto_step(with("capped", 1.0), true));
  EXPECT_TRUE(slow_setting_notes(with("viscous", 1.0), true, false).empty());
  Config fixed = with("viscous", 5.0);
  fixed.run.dt = 1e-11;
  EXPECT_TRUE(slow_setting_notes(fixed, true, false).empty());
  // Mass scaling: the damping limit binds no step.
  EXPECT_TRUE(slow_setting_notes(with("viscous", 5.0), true, true).empty());
}

}  // namespace
}  // namespace agglo
