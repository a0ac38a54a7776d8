#include <gtest/gtest.h>

#include <random>

#include "sim_hal/operator/min_jerk.h"

namespace teleloco::sim {
namespace {

TEST(MinJerkSegment, BoundaryConditions) {
  MinJerkSegment segment;
  const Vec3 p0(0.1, -0.2, 0.3), v0(0.2, 0.0, -0.1), a0(0.5, -0.3, 0.0);
  const Vec3 p1(0.4, 0.1, 0.2), v1(0.0, 0.1, 0.05);
  segment.set(p0, v0, a0, p1, v1, 0.8);
  Vec3 p, v, a;
  segment.evaluate(0.0, p, v, a);
  EXPECT_LT((p - p0).norm(), 1e-12);
  EXPECT_LT((v - v0).norm(), 1e-12);
  EXPECT_LT((a - a0).norm(), 1e-12);
  segment.evaluate(0.8 - 1e-9, p, v, a);
  EXPECT_LT((p - p1).norm(), 1e-8);
  EXPECT_LT((v - v1).norm(), 1e-6);
  EXPECT_LT(a.norm(), 1e-5);
  // Past the end it keeps the end velocity.
  segment.evaluate(1.0, p, v, a);
  EXPECT_LT((p - (p1 + 0.2 * v1)).norm(), 1e-12);
}

TEST(MinJerkSegment, RestToRestPeakSpeedAndAccel) {
  MinJerkSegment segment;
  const double D = 0.3;
  const double T = 1.2;
  segment.set(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3(D, 0, 0), Vec3::Zero(), T);
  double peak_v = 0.0;
  double peak_a = 0.0;
  Vec3 p, v, a;
  for (int i = 0; i <= 12000; ++i) {
    segment.evaluate(T * i / 12000.0, p, v, a);
    peak_v = std::max(peak_v, v.norm());
    peak_a = std::max(peak_a, a.norm());
  }
  EXPECT_NEAR(peak_v, 1.875 * D / T, 1e-9);
  EXPECT_NEAR(peak_v, MinJerkSegment::restToRestPeakSpeed(D, T), 1e-9);
  EXPECT_NEAR(peak_a, MinJerkSegment::restToRestPeakAccel(D, T), 1e-6);
  segment.evaluate(T / 2, p, v, a);
  EXPECT_NEAR(p.x(), D / 2, 1e-12);
}

TEST(HandPlanner, RespectsLimitsUnderRandomReplans) {
  PlanLimits limits;
  limits.speed = Vec3(0.4, 0.3, 0.5);
  limits.accel = Vec3(1.0, 1.5, 0.8);
  limits.min_duration = 0.2;
  HandPlanner planner(limits);
  planner.reset(Vec3::Zero(), 0.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  double t = 0.0;
  double worst_v = 0.0;
  double worst_a = 0.0;
  double fastest = 0.0;
  for (int look = 0; look < 400; ++look) {
    const Vec3 goal(u(rng), u(rng), u(rng));
    const Vec3 goal_velocity = look % 3 == 0 ? Vec3(u(rng), u(rng), u(rng)) : Vec3::Zero();
    planner.replan(t, goal, goal_velocity);
    for (int k = 0; k < 150; ++k) {  // replans every 150 ms, mid-movement
      t += 1e-3;
      planner.advance(t);
      worst_v = std::max(worst_v, planner.velocity().cwiseQuotient(limits.speed).norm());
      worst_a = std::max(worst_a, planner.acceleration().cwiseQuotient(limits.accel).norm());
      fastest = std::max(fastest, planner.velocity().norm());
    }
  }
  EXPECT_LE(worst_v, 1.0);
  EXPECT_LE(worst_a, 1.0);
  EXPECT_GT(worst_v, 0.5);  // the limits are used, not just respected by standing still
  // Continuity across replans: the plan starts from its own state.
  planner.advance(t);
  const Vec3 before = planner.position();
  planner.replan(t, Vec3(1, 1, 1), Vec3::Zero());
  EXPECT_LT((planner.position() - before).norm(), 1e-12);
}

TEST(HandPlanner, ReachesTheGoalAndStops) {
  HandPlanner planner(PlanLimits{});
  planner.reset(Vec3::Zero(), 0.0);
  planner.replan(0.0, Vec3(0.3, 0.0, -0.1), Vec3::Zero());
  const double T = planner.segment().duration();
  // At the limits: 1.875·D/T ≤ 0.35 m/s and 5.77·D/T² ≤ 1.5 m/s².
  const double D = std::hypot(0.3, 0.1);
  EXPECT_GE(T, 1.875 * D / 0.35 - 1e-9);
  EXPECT_GE(T, std::sqrt(5.7735 * D / 1.5) - 1e-9);
  planner.advance(T + 0.5);
  EXPECT_LT((planner.position() - Vec3(0.3, 0.0, -0.1)).norm(), 1e-9);
  EXPECT_LT(planner.velocity().norm(), 1e-9);
}

}  // namespace
}  // namespace teleloco::sim
