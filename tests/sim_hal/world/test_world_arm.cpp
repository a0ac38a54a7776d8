// The ODE arm against our model built from the same URDF: statics, dynamics, kinematics, limits.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "tests/sim_hal/world/world_test_support.h"
#include "tests/support/random_states.h"

namespace teleloco::sim {
namespace {

using test::defaultSettings;
using test::gravityTorque;

int stepsFor(double seconds, double step) { return static_cast<int>(std::lround(seconds / step)); }

double rotationError(const Mat3& a, const Mat3& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

std::vector<VecN> someConfigurations() {
  VecN a = test::readyQ();
  VecN b;
  b << 0.5, 0.3, -0.4, -1.5, 0.6, 2.2, -0.3;
  VecN c;
  c << -1.2, -0.9, 1.0, -2.2, -1.0, 0.8, 1.5;
  VecN d;
  d << 0.0, 1.0, 0.0, -0.5, 0.0, 3.4, 0.0;  // joint 5 beyond π: the hinge must not wrap
  return {a, b, c, d};
}

// 1. With g(q) from our model the follower arm holds still; without it, it falls.
TEST(WorldArm, GravityTorqueFromOurModelHoldsTheFollowerStill) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  for (const VecN& q0 : someConfigurations()) {
    WorldSettings s = defaultSettings();
    s.follower_q0 = q0;
    s.with_leader = false;
    World world(model, s);
    world.setWheelCommand(WheelSpeeds::Zero());
    const int steps = static_cast<int>(std::lround(2.0 / s.step));
    for (int k = 0; k < steps; ++k) {
      world.setFollowerTorque(
          gravityTorque(model, *data, world.followerQ(), world.truth().arm_root.R));
      world.step();
    }
    EXPECT_LT((world.followerQ() - q0).cwiseAbs().maxCoeff(), 1e-3) << q0.transpose();
    EXPECT_LT(world.truth().base_pose.head<2>().norm(), 1e-3);

    World falling(model, s);
    for (int k = 0; k < steps; ++k) falling.step();
    EXPECT_GT((falling.followerQ() - q0).cwiseAbs().maxCoeff(), 0.1) << q0.transpose();
  }
}

// 2. One small step from rest: ODE's q̈ equals H(q)⁻¹(τ − g(q)) of our model.
TEST(WorldArm, AccelerationFromRestMatchesOurModelsDynamics) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  teleloco::test::RandomStates random(model, 7);
  double worst = 0.0;
  for (int sample = 0; sample < 8; ++sample) {
    WorldSettings s = defaultSettings();
    s.step = 1e-4;
    // Away from the limits, so no stop row acts.
    VecN q = random.q();
    const VecN mid = 0.5 * (model.q_min + model.q_max);
    q = mid + 0.7 * (q - mid);
    s.leader_q0 = q;
    World world(model, s);
    const VecN tau = random.symmetric(1.0).cwiseProduct(0.3 * model.tau_max);
    world.setLeaderTorque(tau);
    // Every other sample also pushes the handle: force at its origin and torque, in W.
    Vec6 wrench = Vec6::Zero();
    if (sample % 2 == 1) {
      wrench << random.symmetric(20.0).head<3>(), random.symmetric(2.0).head<3>();
    }
    world.setHandWrench(wrench);
    world.step();
    const VecN qdd_ode = world.leaderQd() / s.step;

    const VecN g = gravityTorque(model, *data, q, s.leader_root.R);
    computeInertiaMatrix(model, *data);
    computeJacobian(*data);
    const Mat3 Rt = s.leader_root.R.transpose();
    Vec6 wrench_root;
    wrench_root << Rt * wrench.head<3>(), Rt * wrench.tail<3>();
    const VecN qdd_model = data->H.ldlt().solve(tau - g + data->J.transpose() * wrench_root);
    const double rel = (qdd_ode - qdd_model).norm() / qdd_model.norm();
    EXPECT_LT(rel, 0.02) << "q " << q.transpose() << "\node " << qdd_ode.transpose()
                         << "\nmodel " << qdd_model.transpose();
    EXPECT_EQ(world.leaderTorque(), tau);
    worst = std::max(worst, rel);
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

void expectTipsMatchModel(const Model& model, Data& data, const World& world, double tol) {
  // Twists: the same drift gives velocity errors ERP/h times larger, relative to 1 m/s.
  const double twist_tol = tol * 1e3;
  const WorldTruth& t = world.truth();
  forwardKinematics(model, data, world.followerQ());
  const Pose follower = t.arm_root * data.oMtip;
  EXPECT_LT((t.follower_tip.p - follower.p).norm(), tol);
  EXPECT_LT(rotationError(t.follower_tip.R, follower.R), tol);

  forwardKinematics(model, data, world.leaderQ());
  computeJacobian(data);
  const Pose leader = t.leader_root * data.oMtip;
  EXPECT_LT((t.handle.p - leader.p).norm(), tol);
  EXPECT_LT(rotationError(t.handle.R, leader.R), tol);
  // The handle twist from the ODE bodies equals J q̇ (fixed root), rotated into W.
  Vec6 twist = data.J * world.leaderQd();
  twist.head<3>() = t.leader_root.R * twist.head<3>().eval();
  twist.tail<3>() = t.leader_root.R * twist.tail<3>().eval();
  EXPECT_LT((t.handle_twist - twist).norm(), twist_tol * (1.0 + twist.norm()));
}

/// Holds an arm near q_ref: g(q) plus a joint PD, as a controller would. The damping gain is
/// kept well inside explicit stability for the light wrist (K_d·h/I < 2 up to h = 1 ms).
VecN holdTorque(const Model& model, Data& data, const VecN& q, const VecN& qd, const VecN& q_ref,
                const Mat3& R_root) {
  return gravityTorque(model, data, q, R_root) + 100.0 * (q_ref - q) - 5.0 * qd;
}

// 3. The tip poses the world reports are our model's FK composed with the arm roots: at q0,
// during a fast fall (ODE's joints drift apart by O(h²ω²r/ERP) there, so looser), and at rest
// again after the motion (exact).
TEST(WorldArm, TipPosesEqualOurForwardKinematics) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  WorldSettings s = defaultSettings();
  s.base_start = Vec3(1.0, -2.0, 0.7);
  s.arm_mount.R = Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix();
  s.leader_root.R = Eigen::AngleAxisd(-0.5, Vec3::UnitZ()).toRotationMatrix();
  s.follower_q0 = someConfigurations()[1];
  s.leader_q0 = someConfigurations()[3];
  World world(model, s);
  EXPECT_EQ(world.truth().time, 0.0);
  EXPECT_LT((world.followerQ() - s.follower_q0).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((world.leaderQ() - s.leader_q0).cwiseAbs().maxCoeff(), 1e-12);
  {
    SCOPED_TRACE("at q0");
    expectTipsMatchModel(model, *data, world, 1e-6);
  }
  EXPECT_EQ(world.truth().leader_root.p, s.leader_root.p);

  // Fall under gravity for 0.3 s with the base turning and driving.
  world.setWheelCommand(wheelSpeedsFromTwist(s.geometry, Vec3(0.3, 0.1, 0.4)));
  for (int k = 0; k < stepsFor(0.3, s.step); ++k) world.step();
  EXPECT_GT((world.followerQ() - s.follower_q0).norm(), 0.05);
  EXPECT_GT((world.leaderQ() - s.leader_q0).norm(), 0.05);
  {
    SCOPED_TRACE("falling");
    expectTipsMatchModel(model, *data, world, 1e-4);
  }
  // Brought to rest where they are, the joints' drift is gone and the match is exact again.
  world.setWheelCommand(WheelSpeeds::Zero());
  const VecN qf = world.followerQ();
  const VecN ql = world.leaderQ();
  for (int k = 0; k < stepsFor(1.0, s.step); ++k) {
    world.setFollowerTorque(holdTorque(model, *data, world.followerQ(), world.followerQd(), qf,
                                       world.truth().arm_root.R));
    world.setLeaderTorque(holdTorque(model, *data, world.leaderQ(), world.leaderQd(), ql,
                                     s.leader_root.R));
    world.step();
  }
  {
    SCOPED_TRACE("at rest after motion");
    expectTipsMatchModel(model, *data, world, 1e-6);
  }
  const WorldTruth& t = world.truth();
  EXPECT_NEAR(t.time, 1.3, 1e-12);
  const Mat3 Rb = Eigen::AngleAxisd(t.base_pose.z(), Vec3::UnitZ()).toRotationMatrix();
  EXPECT_LT((t.arm_root.R - Rb * s.arm_mount.R).norm(), 1e-12);
  EXPECT_LT((t.arm_root.p - (Vec3(t.base_pose.x(), t.base_pose.y(), 0.0) + Rb * s.arm_mount.p))
                .norm(),
            1e-12);
  EXPECT_EQ(t.follower_q, world.followerQ());
}

// 5. A joint driven into its stop with its full torque stays within 0.02 rad of the limit,
// including joint 5 whose upper limit (3.75 rad) lies beyond π. The other joints are held by
// a PD, as a controller would. A stop is a velocity-level constraint that acts once the joint
// is past it, so the overshoot is one step of the impact speed, q̇·h: the flange joint (6),
// whose link has almost no inertia about its axis, reaches ~100 rad/s under its 12 N·m over
// its 5.8 rad range, far beyond the Panda's 2.6 rad/s, and overshoots by that bound instead.
TEST(WorldArm, JointStopsHoldAgainstFullTorque) {
  const Model& model = teleloco::test::pandaModel();
  auto data = std::make_unique<Data>();
  struct Case {
    int joint;
    double sign;
  };
  for (const Case c : {Case{0, -1.0}, Case{1, 1.0}, Case{3, 1.0}, Case{3, -1.0}, Case{5, 1.0},
                       Case{5, -1.0}, Case{6, 1.0}}) {
    WorldSettings s = defaultSettings();
    World world(model, s);
    double worst = 0.0;  // the driven joint's largest excursion beyond its limit [rad]
    double peak_speed = 0.0;
    for (int k = 0; k < stepsFor(2.0, s.step); ++k) {
      VecN tau = holdTorque(model, *data, world.leaderQ(), world.leaderQd(), s.leader_q0,
                            s.leader_root.R);
      tau(c.joint) = c.sign * 10.0 * model.tau_max(c.joint);  // clamped to τmax by the world
      world.setLeaderTorque(tau);
      world.step();
      const double q = world.leaderQ()(c.joint);
      worst = std::max({worst, q - model.q_max(c.joint), model.q_min(c.joint) - q});
      peak_speed = std::max(peak_speed, std::abs(world.leaderQd()(c.joint)));
    }
    SCOPED_TRACE("joint " + std::to_string(c.joint) + ", peak speed " +
                 std::to_string(peak_speed) + " rad/s");
    EXPECT_EQ(std::abs(world.leaderTorque()(c.joint)), model.tau_max(c.joint));
    EXPECT_LE(worst, 1.1 * peak_speed * s.step);
    if (c.joint != 6) {
      EXPECT_LT(worst, 0.02);
    }
    const double limit = c.sign > 0 ? model.q_max(c.joint) : model.q_min(c.joint);
    EXPECT_NEAR(world.leaderQ()(c.joint), limit, 1e-3);  // pressed against the stop, at rest
  }
}

}  // namespace
}  // namespace teleloco::sim
