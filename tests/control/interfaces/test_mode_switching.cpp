// Mode logic and bumpless switching: no step in any command at any transition.
#include <gtest/gtest.h>

#include "control/base/mecanum.h"
#include "control/interfaces/arm_teleoperation.h"
#include "control/interfaces/mouse_teleoperation.h"
#include "control/interfaces/operator_reference.h"
#include "control/model/dynamics.h"
#include "control/model/operational_space.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

TEST(ModeManager, ButtonsToggleAndKeysSelect) {
  ModeManager m;
  EXPECT_EQ(m.control(), ControlMode::kLocomotion);
  ModeChange c = m.update({true, false, false, false});
  EXPECT_TRUE(c.entered_manipulation);
  EXPECT_EQ(m.control(), ControlMode::kManipulation);
  c = m.update({false, true, false, false});
  EXPECT_TRUE(c.motion_changed);
  EXPECT_EQ(m.motion(), MotionMode::kRotation);
  c = m.update({false, false, false, true});  // already in manipulation: nothing happens
  EXPECT_FALSE(c.entered_manipulation || c.entered_locomotion);
  c = m.update({false, false, true, false});
  EXPECT_TRUE(c.entered_locomotion);
  c = m.update({true, false, false, false});
  EXPECT_TRUE(c.entered_manipulation);
}

/// The robot's half, unbounded for these tests (the bound is tested on its own).
constexpr ReferenceBounds kUnbounded{1.0, 3.0};

/// Drives the mouse pipeline (the station's offset, the robot's composition) and the base limiter
/// at 1 kHz (mouse at 50 Hz) with the stick held, switching modes every 0.5 s, and returns the
/// largest per-tick change of the base twist and of the reference position.
TEST(MouseTeleoperation, EverySwitchIsBumpless) {
  MotionAxisSettings axes;
  MouseMappingSettings mapping;
  Pose tip;
  tip.p = Vec3(0.5, 0.0, 0.4);
  MouseTeleoperation mouse(axes, mapping, 0.02);
  OperatorReference robot(kUnbounded);
  robot.anchor(tip);
  BaseLimits limits;
  BaseTwistLimiter base(MecanumGeometry{}, limits);
  const Vec6 held = (Vec6() << 300, 120, 0, 0, 0, 200).finished();
  double largest_twist_step = 0.0;
  double largest_reference_step = 0.0;
  Vec3 previous_twist = Vec3::Zero();
  Pose previous_reference = robot.reference().pose;
  int switches = 0;
  for (int tick = 0; tick < 4000; ++tick) {
    if (tick % 20 == 0) {
      ModeRequest request;
      request.toggle_control = tick % 500 == 0 && tick > 0;
      request.toggle_motion = tick % 1000 == 260;
      switches += request.toggle_control ? 1 : 0;
      if (mouse.sample(held, request).entered_manipulation) robot.anchor(tip);
      if (mouse.modes().control() == ControlMode::kManipulation) {
        robot.update(OffsetFrame::kAnchorTip, mouse.offset(), mouse.twist(), tip);
      }
      // The follower tracks its reference (perfectly, for this test).
      tip = robot.reference().pose;
    }
    const Vec3& v = base.update(mouse.baseTwist(), 1e-3);
    largest_twist_step = std::max(largest_twist_step, (v - previous_twist).cwiseAbs().maxCoeff());
    largest_reference_step =
        std::max(largest_reference_step, (robot.reference().pose.p - previous_reference.p).norm());
    previous_twist = v;
    previous_reference = robot.reference().pose;
  }
  EXPECT_EQ(switches, 7);
  // The base never changes faster than its acceleration limit allows in one tick.
  EXPECT_LE(largest_twist_step, limits.a_max.maxCoeff() * 1e-3 + 1e-12);
  // The reference moves at most one maximum increment per mouse sample: no jump at re-anchoring.
  EXPECT_LE(largest_reference_step, mapping.step_translation * std::sqrt(3.0) + 1e-12);
}

TEST(MouseTeleoperation, EnteringManipulationStartsTheOffsetAgain) {
  MouseTeleoperation mouse(MotionAxisSettings{}, MouseMappingSettings{}, 0.02);
  mouse.sample(Vec6::Zero(), {true, false, false, false});  // manipulation
  const Vec6 push = (Vec6() << 350, 0, 0, 0, 0, 0).finished();
  for (int i = 0; i < 50; ++i) mouse.sample(push, {});
  EXPECT_GT(mouse.offset().p.norm(), 0.05);
  EXPECT_GT(mouse.twist().norm(), 0.1);
  mouse.sample(Vec6::Zero(), {true, false, false, false});  // locomotion
  EXPECT_EQ(mouse.twist(), Vec6::Zero());
  EXPECT_TRUE(mouse.sample(Vec6::Zero(), {true, false, false, false}).entered_manipulation);
  EXPECT_EQ(mouse.offset().p, Vec3::Zero());
  EXPECT_TRUE(mouse.offset().R.isIdentity());
}

TEST(ArmTeleoperation, EverySwitchIsBumplessOnTheLeaderAndTheFollowerReference) {
  // The leader arm moved slowly by the operator (scripted), keys switching every 0.4 s; the
  // follower tracks its reference perfectly.
  const Model model = loadUrdfModel(std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf");
  const VecN ergonomic = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
  Data leader;
  updateModel(model, leader, ergonomic, VecN::Zero());
  PivotReference pivot;
  pivot.pose = leader.oMtip;
  LeaderImpedanceSettings impedance;
  impedance.nullspace_posture = ergonomic;
  impedance.ramp_time = 0.3;
  Pose follower_tip;
  follower_tip.p = Vec3(0.6, 0.0, 0.3);
  ArmTeleoperation arm(impedance, HandleVelocityPlanner{}, pivot, Mat3::Identity(), 1.0,
                       ControlMode::kManipulation);
  OperatorReference robot(kUnbounded);
  robot.anchor(follower_tip);
  arm.anchor(leader.oMtip);
  BaseTwistLimiter base(MecanumGeometry{}, BaseLimits{});
  arm.update(leader, {}, 1e-3);
  VecN previous_tau = arm.leaderTorque();
  Vec3 previous_twist = Vec3::Zero();
  double largest_tau_step = 0.0;
  double largest_twist_step = 0.0;
  double largest_reference_step = 0.0;
  int switches = 0;
  for (int tick = 1; tick < 4000; ++tick) {
    const double t = tick * 1e-3;
    const VecN qd = 0.05 * VecN::Constant(std::cos(t));
    const VecN q = ergonomic + 0.05 * VecN::Constant(std::sin(t));
    updateModel(model, leader, q, qd);
    computeCoriolisMatrix(model, leader);
    computeOperationalCoriolis(leader);
    ModeRequest keys;
    if (tick % 400 == 0) {
      ++switches;
      (arm.modes().control() == ControlMode::kLocomotion ? keys.select_manipulation
                                                          : keys.select_locomotion) = true;
    }
    const Pose reference_before = robot.reference().pose;
    if (arm.update(leader, keys, 1e-3).entered_manipulation) robot.anchor(follower_tip);
    if (arm.modes().control() == ControlMode::kManipulation) {
      robot.update(OffsetFrame::kRoot, arm.offset(), arm.twist(), follower_tip);
    }
    follower_tip = robot.reference().pose;
    const Vec3& v = base.update(arm.baseTwist(), 1e-3);
    largest_tau_step = std::max(largest_tau_step, (arm.leaderTorque() - previous_tau).cwiseAbs().maxCoeff());
    largest_twist_step = std::max(largest_twist_step, (v - previous_twist).cwiseAbs().maxCoeff());
    largest_reference_step =
        std::max(largest_reference_step, (robot.reference().pose.p - reference_before.p).norm());
    previous_tau = arm.leaderTorque();
    previous_twist = v;
  }
  EXPECT_EQ(switches, 9);
  // Leader: the torque blends between its laws, so no tick changes it by much.
  EXPECT_LT(largest_tau_step, 0.5);
  EXPECT_LE(largest_twist_step, BaseLimits{}.a_max.maxCoeff() * 1e-3 + 1e-12);
  // The handle moves < 0.1 mm per tick here: so does the reference, switches included.
  EXPECT_LT(largest_reference_step, 1e-4);
}

TEST(MouseTeleoperation, AllocatesNothing) {
  MouseTeleoperation mouse(MotionAxisSettings{}, MouseMappingSettings{}, 0.02);
  const Vec6 held = (Vec6() << 300, 120, 0, 0, 0, 200).finished();
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    ModeRequest r;
    r.toggle_control = i % 100 == 0;
    mouse.sample(held, r);
    checksum += mouse.offset().p(0) + mouse.baseTwist()(0) + mouse.twist()(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
