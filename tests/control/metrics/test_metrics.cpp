// Table I and Table II measures against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "control/metrics/metrics.h"
#include "tests/support/alloc_guard.h"

namespace teleloco {
namespace {

TEST(PathTrackingMetrics, ConstantOffsetCircle) {
  PathTrackingMetrics m(Vec3(0.5, 0.0, 0.2), 0.1);
  // 1 s on a circle of radius 0.12 (2 cm outside), 1 ms samples; height does not count.
  for (int i = 0; i < 1000; ++i) {
    const double a = 2 * M_PI * i / 1000.0;
    m.add(Vec3(0.5 + 0.12 * std::cos(a), 0.12 * std::sin(a), 0.3), 0.08, 1e-3);
  }
  EXPECT_NEAR(m.duration(), 1.0, 1e-12);
  EXPECT_NEAR(m.mean(), 0.02, 1e-12);
  EXPECT_NEAR(m.rms(), 0.02, 1e-12);
  EXPECT_NEAR(m.standardDeviation(), 0.0, 1e-7);
  EXPECT_NEAR(m.meanManipulability(), 0.08, 1e-12);
}

TEST(PathTrackingMetrics, TimeWeightedTwoLevelError) {
  PathTrackingMetrics m(Vec3::Zero(), 1.0);
  m.add(Vec3(1.03, 0, 0), 0.1, 3.0);  // +3 cm for 3 s
  m.add(Vec3(0.99, 0, 0), 0.2, 1.0);  // −1 cm for 1 s
  const double mu = (0.03 * 3 - 0.01) / 4;
  EXPECT_NEAR(m.mean(), mu, 1e-12);
  EXPECT_NEAR(m.rms(), std::sqrt((0.0009 * 3 + 0.0001) / 4), 1e-12);
  EXPECT_NEAR(m.standardDeviation(),
              std::sqrt((3 * std::pow(0.03 - mu, 2) + std::pow(-0.01 - mu, 2)) / 4), 1e-12);
  EXPECT_NEAR(m.meanManipulability(), 0.125, 1e-12);
}

TEST(TargetScore, TableOneRules) {
  // Subject S1 with the arm in Table I: 7 red, 3 yellow, 5 green, 10 wrong → 22 points.
  TargetScore s;
  for (int i = 0; i < 7; ++i) s.hit(TargetColour::kRed);
  for (int i = 0; i < 3; ++i) s.hit(TargetColour::kYellow);
  for (int i = 0; i < 5; ++i) s.hit(TargetColour::kGreen);
  for (int i = 0; i < 10; ++i) s.miss();
  EXPECT_EQ(s.score(), 22);
}

TEST(Metrics, AccumulateWithoutAllocating) {
  PathTrackingMetrics m(Vec3::Zero(), 0.1);
  TargetScore score;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    m.add(Vec3(0.1 + 1e-4 * i, 0, 0), 0.05, 1e-3);
    if (i % 100 == 0) score.hit(TargetColour::kGreen);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_GT(m.rms(), 0.0);
  EXPECT_EQ(score.score(), 100);
}

}  // namespace
}  // namespace teleloco
