#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sim_hal/operator/path_tracking_referee.h"
#include "sim_hal/operator/target_selection_referee.h"

namespace teleloco::sim {
namespace {

constexpr double kDt = 1e-3;

Circle testCircle() { return Circle{Vec3(2.0, 0.5, 0.6), 0.1}; }

WorldTruth tipAt(double t, const Vec3& p) {
  WorldTruth truth;
  truth.time = t;
  truth.follower_tip.p = p;
  return truth;
}

TEST(PathTrackingReferee, PerfectOffsetCircle) {
  const Circle c = testCircle();
  PathTrackingReferee referee(c);
  const double r = c.radius + 0.01;
  const double omega = 0.6;
  const double T = 5.0 * 2.0 * std::numbers::pi / omega;
  double t = 0.0;
  for (; t < T + 1.0 && !referee.done(); t += kDt) {
    const double a = omega * t;
    referee.observe(tipAt(t, c.centre + r * Vec3(std::cos(a), std::sin(a), 0.0)), 0.08, kDt);
  }
  ASSERT_TRUE(referee.done());
  EXPECT_NEAR(referee.metrics().mean(), 0.01, 1e-9);
  EXPECT_NEAR(referee.metrics().rms(), 0.01, 1e-9);
  EXPECT_NEAR(referee.metrics().standardDeviation(), 0.0, 1e-6);
  EXPECT_NEAR(referee.metrics().meanManipulability(), 0.08, 1e-12);
  EXPECT_NEAR(referee.turns(), 5.0, 1e-3);
  EXPECT_NEAR(referee.drawTime(), T, 2e-3);
  EXPECT_NEAR(referee.taskTime(), T, 2e-3);
  EXPECT_FALSE(referee.passedTimeout());
}

TEST(PathTrackingReferee, NoisyCircleStandardDeviation) {
  const Circle c = testCircle();
  PathTrackingReferee referee(c);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.004);
  const double omega = -0.8;  // clockwise counts too
  for (double t = 0.0; t < 60.0 && !referee.done(); t += kDt) {
    const double a = omega * t;
    const double r = c.radius + 0.005 + noise(rng);
    referee.observe(tipAt(t, c.centre + r * Vec3(std::cos(a), std::sin(a), 0.0)), 0.08, kDt);
  }
  ASSERT_TRUE(referee.done());
  EXPECT_NEAR(referee.metrics().mean(), 0.005, 3e-4);
  EXPECT_NEAR(referee.metrics().standardDeviation(), 0.004, 2e-4);
  EXPECT_NEAR(referee.metrics().rms(), std::hypot(0.005, 0.004), 3e-4);
}

TEST(PathTrackingReferee, DrawingStartsOnlyNearThePathInItsPlane) {
  const Circle c = testCircle();
  PathTrackingReferee referee(c);
  double t = 0.0;
  // Above the plane by 5 cm, on the radius: not yet.
  for (int k = 0; k < 100; ++k, t += kDt) {
    referee.observe(tipAt(t, c.centre + Vec3(c.radius, 0.0, 0.05)), 0.1, kDt);
  }
  EXPECT_FALSE(referee.drawing());
  // In the plane but at the centre: not yet.
  for (int k = 0; k < 100; ++k, t += kDt) referee.observe(tipAt(t, c.centre), 0.1, kDt);
  EXPECT_FALSE(referee.drawing());
  EXPECT_DOUBLE_EQ(referee.metrics().duration(), 0.0);
  referee.observe(tipAt(t, c.centre + Vec3(c.radius + 0.015, 0.0, 0.02)), 0.1, kDt);
  EXPECT_TRUE(referee.drawing());
  EXPECT_NEAR(referee.turns(), 0.0, 1e-12);
  // Back and forth never adds up to turns.
  for (int k = 0; k < 5000; ++k, t += kDt) {
    const double a = 0.5 * std::sin(k * 1e-2);
    referee.observe(tipAt(t, c.centre + c.radius * Vec3(std::cos(a), std::sin(a), 0.0)), 0.1, kDt);
  }
  EXPECT_LT(referee.turns(), 0.1);
  EXPECT_FALSE(referee.done());
}

TEST(PathTrackingReferee, Timeout) {
  PathTrackingRefereeSettings settings;
  settings.timeout = 1.0;
  PathTrackingReferee referee(testCircle(), settings);
  for (double t = 0.0; t < 1.5; t += kDt) referee.observe(tipAt(t, Vec3::Zero()), 0.1, kDt);
  EXPECT_TRUE(referee.passedTimeout());
  EXPECT_FALSE(referee.done());
}

TEST(TargetSelectionReferee, EdgeTriggeredTouchesAndScore) {
  Conveyor conveyor(ConveyorSettings{});
  TargetSelectionReferee referee(conveyor);
  const double h = conveyor.settings().surface_height;
  double t = 0.0;
  auto observeAt = [&](const Vec3& p) {
    referee.observe(tipAt(t, p));
    t += kDt;
  };
  observeAt(Vec3(0.68, 0.0, h + 0.1));  // armed above the belt
  // Follow target 2 (whatever its colour) and dip onto it.
  conveyor.update(t);
  const std::size_t i = 2;
  const TargetColour colour = conveyor.targets()[i].colour;
  for (int k = 0; k < 50; ++k) observeAt(conveyor.targets()[i].centre + Vec3(0, 0, 0.005));
  EXPECT_EQ(referee.touches(), 1);  // held low: counted once
  EXPECT_EQ(referee.score().score(), Conveyor::points(colour));
  // Rising only to +0.02 (below re-arm) and down again: no new touch.
  for (int k = 0; k < 20; ++k) observeAt(conveyor.targets()[i].centre + Vec3(0, 0, 0.02));
  for (int k = 0; k < 20; ++k) observeAt(conveyor.targets()[i].centre + Vec3(0, 0, 0.0));
  EXPECT_EQ(referee.touches(), 1);
  // Up above +0.03, then down between disks: a wrong one.
  for (int k = 0; k < 20; ++k) observeAt(conveyor.targets()[i].centre + Vec3(0, 0, 0.05));
  for (int k = 0; k < 20; ++k) observeAt(conveyor.targets()[i].centre + Vec3(0, 0.1, 0.0));
  EXPECT_EQ(referee.touches(), 2);
  EXPECT_EQ(referee.score().wrong, 1);
  EXPECT_EQ(referee.score().score(), Conveyor::points(colour) - 1);
  // After the minute nothing counts.
  while (t < 60.5) observeAt(Vec3(0.68, 0.0, h + 0.1));
  observeAt(Vec3(0.68, 0.1, h));
  EXPECT_TRUE(referee.done());
  EXPECT_EQ(referee.touches(), 2);
}

}  // namespace
}  // namespace teleloco::sim
