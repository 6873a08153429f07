// How a study shares the machine (apps/study/share.hpp): the configured split kept as it is, and
// the one chosen from the cores, the points and the memory, worked out here case by case.
#include <gtest/gtest.h>

#include "share.hpp"

namespace agglo::study {
namespace {

constexpr double GB = 1e9;

TEST(MachineShare, FromTheMachineIsOneThreadAPointOnEveryCore) {
  const MachineShare two = machine_share(0, 0, 99, 2, 0.1 * GB, 20 * GB);
  EXPECT_EQ(two.jobs, 2);
  EXPECT_EQ(two.threads, 1);
  EXPECT_NE(two.reason.find("2 cores, 99 points to run"), std::string::npos) << two.reason;
  const MachineShare sixteen = machine_share(0, 0, 99, 16, 0.1 * GB, 20 * GB);
  EXPECT_EQ(sixteen.jobs, 16);
  EXPECT_EQ(sixteen.threads, 1);
}

TEST(MachineShare, FewerPointsThanCoresGiveTheCoresLeftToEachPoint) {
  const MachineShare s = machine_share(0, 0, 3, 16, 0.1 * GB, 20 * GB);
  EXPECT_EQ(s.jobs, 3);
  EXPECT_EQ(s.threads, 5);  // 16 / 3, rounded down: never more threads than cores
  const MachineShare one = machine_share(0, 0, 1, 16, 0.1 * GB, 20 * GB);
  EXPECT_EQ(one.jobs, 1);
  EXPECT_EQ(one.threads, 16);
}

TEST(MachineShare, MemoryBoundsThePointsAtOnce) {
  // 4 GB a point, 10 GB available: two at once, the 16 cores shared between them.
  const MachineShare s = machine_share(0, 0, 99, 16, 4 * GB, 10 * GB);
  EXPECT_EQ(s.jobs, 2);
  EXPECT_EQ(s.threads, 8);
  EXPECT_NE(s.reason.find("memory for 2 at once"), std::string::npos) << s.reason;
  // Not even one fits: one at once, for check_memory to refuse by name.
  EXPECT_EQ(machine_share(0, 0, 99, 16, 40 * GB, 10 * GB).jobs, 1);
  // Unknown memory (0): no bound.
  EXPECT_EQ(machine_share(0, 0, 99, 16, 4 * GB, 0).jobs, 16);
}

TEST(MachineShare, WhatIsConfiguredIsKeptAndTheRestFilledIn) {
  const MachineShare both = machine_share(3, 4, 99, 2, 0.1 * GB, 20 * GB);  // beyond the cores
  EXPECT_EQ(both.jobs, 3);
  EXPECT_EQ(both.threads, 4);
  EXPECT_EQ(both.reason, "as configured");
  const MachineShare jobs = machine_share(4, 0, 99, 16, 0.1 * GB, 20 * GB);
  EXPECT_EQ(jobs.jobs, 4);
  EXPECT_EQ(jobs.threads, 4);
  EXPECT_NE(jobs.reason.find("study.threads_per_job from the machine"), std::string::npos);
  const MachineShare threads = machine_share(0, 8, 99, 16, 0.1 * GB, 20 * GB);
  EXPECT_EQ(threads.jobs, 2);
  EXPECT_EQ(threads.threads, 8);
  EXPECT_NE(threads.reason.find("study.jobs from the machine"), std::string::npos);
  // More threads a point than cores: still one point at once.
  EXPECT_EQ(machine_share(0, 32, 99, 16, 0.1 * GB, 20 * GB).jobs, 1);
}

}  // namespace
}  // namespace agglo::study
