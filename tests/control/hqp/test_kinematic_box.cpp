// The combined eq. 17 box: never empty, acceleration-limited, and a joint driven flat out at a
// limit comes to rest in front of it instead of overshooting or freezing early.
#include <gtest/gtest.h>

#include <random>

#include "control/hqp/kinematic_box.h"

namespace teleloco {
namespace {

constexpr double kDt = 1e-3;

KinematicLimits pandaLimits() {
  KinematicLimits l;
  l.q_min << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
  l.q_max << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
  l.qd_max << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61;
  l.qdd_max << 15, 7.5, 10, 12.5, 15, 20, 20;
  return l;
}

VecN midRange(const KinematicLimits& l) { return 0.5 * (l.q_min + l.q_max); }

TEST(BrakingVelocity, StopsExactlyAtTheLimit) {
  for (double d : {0.0, 1e-6, 0.01, 0.5, 3.0}) {
    const double v = brakingVelocity(d, 10.0, kDt);
    EXPECT_GE(v, 0.0);
    EXPECT_NEAR(v * kDt + v * v / (2 * 10.0), d, 1e-12);
  }
  EXPECT_EQ(brakingVelocity(-1.0, 10.0, kDt), 0.0);
}

TEST(KinematicBox, AtRestMidRangeTheAccelerationBoundRules) {
  const KinematicLimits l = pandaLimits();
  VelocityBox box;
  kinematicVelocityBox(l, midRange(l), VecN::Zero(), kDt, box);
  for (int i = 0; i < kDof; ++i) {
    EXPECT_DOUBLE_EQ(box.lower(i), -l.qdd_max(i) * kDt);
    EXPECT_DOUBLE_EQ(box.upper(i), l.qdd_max(i) * kDt);
    EXPECT_EQ(box.source[static_cast<std::size_t>(i)], BoxSource::kAll);
  }
}

TEST(KinematicBox, AtFullSpeedTheVelocityBoundRules) {
  const KinematicLimits l = pandaLimits();
  VelocityBox box;
  kinematicVelocityBox(l, midRange(l), l.qd_max, kDt, box);
  for (int i = 0; i < kDof; ++i) EXPECT_DOUBLE_EQ(box.upper(i), l.qd_max(i));
}

/// Drives every joint with the box's bound towards one limit from mid-range, for 4 s.
void driveFlatOut(bool towards_upper) {
  const KinematicLimits l = pandaLimits();
  VecN q = midRange(l);
  VecN qd = VecN::Zero();
  VelocityBox box;
  for (int step = 0; step < 4000; ++step) {
    kinematicVelocityBox(l, q, qd, kDt, box);
    const VecN next = towards_upper ? box.upper : box.lower;
    for (int i = 0; i < kDof; ++i) {
      ASSERT_LE(box.lower(i), box.upper(i));
      ASSERT_EQ(box.source[static_cast<std::size_t>(i)], BoxSource::kAll) << "step " << step;
      ASSERT_LE(std::abs(next(i) - qd(i)), l.qdd_max(i) * kDt * (1 + 1e-12));
      ASSERT_LE(std::abs(next(i)), l.qd_max(i));
    }
    qd = next;
    q += qd * kDt;
    for (int i = 0; i < kDof; ++i) {
      ASSERT_LE(q(i), l.q_max(i) + 1e-12) << "joint " << i << " step " << step;
      ASSERT_GE(q(i), l.q_min(i) - 1e-12) << "joint " << i << " step " << step;
    }
  }
  // It arrived: at rest, right in front of the limit.
  const VecN limit = towards_upper ? l.q_max : l.q_min;
  EXPECT_LT((q - limit).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(qd.cwiseAbs().maxCoeff(), 0.1);
}

TEST(KinematicBox, FlatOutTowardsTheUpperLimitsStopsInFront) { driveFlatOut(true); }
TEST(KinematicBox, FlatOutTowardsTheLowerLimitsStopsInFront) { driveFlatOut(false); }

TEST(KinematicBox, RandomCommandsInsideTheBoxKeepItViable) {
  const KinematicLimits l = pandaLimits();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  VecN q = midRange(l);
  VecN qd = VecN::Zero();
  VelocityBox box;
  for (int step = 0; step < 200000; ++step) {
    kinematicVelocityBox(l, q, qd, kDt, box);
    for (int i = 0; i < kDof; ++i) {
      ASSERT_EQ(box.source[static_cast<std::size_t>(i)], BoxSource::kAll);
      // Biased towards the bounds so that the limits get visited.
      const double u = unit(rng);
      const double t = u < 0.4 ? 0.0 : u > 0.6 ? 1.0 : unit(rng);
      qd(i) = box.lower(i) + t * (box.upper(i) - box.lower(i));
    }
    q += qd * kDt;
    ASSERT_TRUE(((q - l.q_min).array() >= -1e-12).all() && ((l.q_max - q).array() >= -1e-12).all());
  }
}

TEST(KinematicBox, TooFastForTheBrakingDistanceBrakesAsSafetyDemands) {
  const KinematicLimits l = pandaLimits();
  VecN q = midRange(l);
  q(0) = l.q_max(0) - 0.01;  // 1 cm of range left at full speed: no deceleration can stop it
  VecN qd = VecN::Zero();
  qd(0) = l.qd_max(0);
  VelocityBox box;
  kinematicVelocityBox(l, q, qd, kDt, box);
  EXPECT_EQ(box.source[0], BoxSource::kNoAcceleration);
  EXPECT_EQ(box.lower(0), box.upper(0));
  EXPECT_NEAR(box.upper(0), brakingVelocity(0.01, l.qdd_max(0), kDt), 1e-12);
  EXPECT_EQ(box.source[1], BoxSource::kAll);
}

TEST(KinematicBox, OutsideTheRangeOnlyTheWayBackIsOpen) {
  const KinematicLimits l = pandaLimits();
  VecN q = midRange(l);
  q(3) = l.q_max(3) + 0.02;
  q(5) = l.q_min(5) - 0.02;
  VelocityBox box;
  kinematicVelocityBox(l, q, VecN::Zero(), kDt, box);
  EXPECT_EQ(box.source[3], BoxSource::kOutsideLimits);
  EXPECT_LE(box.upper(3), 0.0);
  EXPECT_LT(box.lower(3), 0.0);  // the way back is open, acceleration-limited
  EXPECT_DOUBLE_EQ(box.lower(3), -l.qdd_max(3) * kDt);
  EXPECT_GE(box.lower(5), 0.0);
  EXPECT_DOUBLE_EQ(box.upper(5), l.qdd_max(5) * kDt);
}

}  // namespace
}  // namespace teleloco
