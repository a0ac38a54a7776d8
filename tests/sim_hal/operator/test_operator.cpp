#include <gtest/gtest.h>

#include <vector>

#include "kinematic_standin.h"
#include "sim_hal/operator/actuation.h"
#include "sim_hal/operator/operator.h"
#include "sim_hal/operator/operator_core.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::sim {
namespace {

using test::KinematicRig;

std::vector<OperatorAction> runPathTracking(InterfaceKind kind, std::uint64_t seed, int ticks) {
  OperatorSettings settings;
  settings.seed = seed;
  const DeviceKnowledge device;
  const SceneLayout layout = pathTrackingLayout();
  KinematicRig rig(kind, layout, device);
  auto op = makePathTrackingOperator(kind, settings, device, layout);
  std::vector<OperatorAction> actions;
  actions.reserve(static_cast<std::size_t>(ticks));
  for (int k = 0; k < ticks; ++k) {
    actions.push_back(op->act(rig.truth()));
    rig.step(actions.back());
  }
  return actions;
}

std::vector<OperatorAction> runTargetSelection(InterfaceKind kind, std::uint64_t seed, int ticks) {
  OperatorSettings settings;
  settings.seed = seed;
  const DeviceKnowledge device;
  const SceneLayout layout = targetSelectionLayout();
  Conveyor conveyor(layout.conveyor);
  KinematicRig rig(kind, layout, device);
  auto op = makeTargetSelectionOperator(kind, settings, device, layout, conveyor);
  std::vector<OperatorAction> actions;
  actions.reserve(static_cast<std::size_t>(ticks));
  for (int k = 0; k < ticks; ++k) {
    conveyor.update(rig.truth().time);
    actions.push_back(op->act(rig.truth()));
    rig.step(actions.back());
  }
  return actions;
}

bool same(const OperatorAction& a, const OperatorAction& b) {
  return a.mouse_axes == b.mouse_axes && a.mouse_buttons == b.mouse_buttons &&
         a.keys_held == b.keys_held && a.hand_wrench == b.hand_wrench;
}

class OperatorDeterminism : public ::testing::TestWithParam<InterfaceKind> {};

void expectDeterministic(const std::vector<OperatorAction>& a, const std::vector<OperatorAction>& b,
                         const std::vector<OperatorAction>& c) {
  const int ticks = static_cast<int>(a.size());
  int identical = 0;
  int differ = 0;
  for (int k = 0; k < ticks; ++k) {
    identical += same(a[static_cast<std::size_t>(k)], b[static_cast<std::size_t>(k)]) ? 1 : 0;
    differ += same(a[static_cast<std::size_t>(k)], c[static_cast<std::size_t>(k)]) ? 0 : 1;
  }
  EXPECT_EQ(identical, ticks);
  EXPECT_GT(differ, ticks / 2);
}

TEST_P(OperatorDeterminism, SameSeedSameActionsDifferentSeedDifferent) {
  const int ticks = 8000;
  expectDeterministic(runPathTracking(GetParam(), 42, ticks),
                      runPathTracking(GetParam(), 42, ticks),
                      runPathTracking(GetParam(), 43, ticks));
  expectDeterministic(runTargetSelection(GetParam(), 42, ticks),
                      runTargetSelection(GetParam(), 42, ticks),
                      runTargetSelection(GetParam(), 43, ticks));
}

INSTANTIATE_TEST_SUITE_P(BothInterfaces, OperatorDeterminism,
                         ::testing::Values(InterfaceKind::kArm, InterfaceKind::kMouse));

TEST(MouseAdapter, WorldVelocityMapsIntoTheEndEffectorFrame) {
  const DeviceKnowledge device;
  const Mat3 down = Vec3(1.0, -1.0, -1.0).asDiagonal();  // flange pointing down
  const double fs = device.mouse_axes.full_scale;
  // +x in W is +x of this EE frame.
  auto counts = mouseCountsForTipVelocity(Vec3(0.1, 0, 0), down, device);
  EXPECT_GT(counts[0], 0.0);
  EXPECT_EQ(counts[1], 0.0);
  EXPECT_EQ(counts[2], 0.0);
  // +y and +z in W are −y and −z of the EE.
  counts = mouseCountsForTipVelocity(Vec3(0, 0.1, 0), down, device);
  EXPECT_LT(counts[1], 0.0);
  EXPECT_EQ(counts[0], 0.0);
  counts = mouseCountsForTipVelocity(Vec3(0, 0, 0.1), down, device);
  EXPECT_LT(counts[2], 0.0);
  // Yawed by 90° about W's z as well: the EE's y axis is W's +x, its x axis W's +y.
  const Mat3 yawed = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix() * down;
  counts = mouseCountsForTipVelocity(Vec3(0.1, 0, 0), yawed, device);
  EXPECT_NEAR(counts[0], 0.0, 1e-9);
  EXPECT_GT(counts[1], 0.0);
  counts = mouseCountsForTipVelocity(Vec3(0, 0.1, 0), yawed, device);
  EXPECT_GT(counts[0], 0.0);
  EXPECT_NEAR(counts[1], 0.0, 1e-9);
  // Rate scale: eq. 1 moves 0.004 m per 50 Hz sample at 100 %, i.e. 0.2 m/s; what the motion
  // axis processor reads back is the wanted percentage; beyond it saturates.
  MotionAxisProcessor processor(device.mouse_axes);
  counts = mouseCountsForTipVelocity(Vec3(0.05, 0, 0), down, device);
  Vec6 raw;
  for (int i = 0; i < 6; ++i) raw(i) = counts[static_cast<std::size_t>(i)];
  EXPECT_NEAR(processor.normalise(raw)(0), 25.0, 1e-9);
  counts = mouseCountsForTipVelocity(Vec3(1.0, 0, 0), down, device);
  EXPECT_NEAR(counts[0], fs, 1e-9);
  // Locomotion: the base frame's (v_x, v_y, ω) on (x, y, rz).
  counts = mouseCountsForBaseTwist(Vec3(0.25, -0.1, 0.3), device);
  for (int i = 0; i < 6; ++i) raw(i) = counts[static_cast<std::size_t>(i)];
  const Vec3 twist =
      baseTwistFromMouse((Vec6() << processor.normalise(raw)(0), processor.normalise(raw)(1),
                          processor.normalise(raw)(5), 0, 0, 0)
                             .finished(),
                         device.mouse_mapping);
  EXPECT_LT((twist - Vec3(0.25, -0.1, 0.3)).norm(), 1e-9);
}

TEST(ArmAdapter, WrenchPullsTheHandleTowardsTheHand) {
  const OperatorSettings settings;
  Pose hand;
  hand.p = Vec3(0.5, 0.2, 1.0);
  Pose handle = hand;
  handle.p += Vec3(-0.02, 0.01, 0.0);
  handle.R = Eigen::AngleAxisd(0.1, Vec3::UnitZ()).toRotationMatrix();
  const Vec6 w = handWrench(hand, Vec3::Zero(), handle, Vec6::Zero(), settings);
  EXPECT_LT((w.head<3>() - 300.0 * Vec3(0.02, -0.01, 0.0)).norm(), 1e-9);
  EXPECT_GT(w.head<3>().dot(hand.p - handle.p), 0.0);
  // Torque turns the handle back to the hand's orientation (−z here).
  EXPECT_NEAR(w(5), -10.0 * 0.1, 1e-9);
  // Damping opposes the handle's motion relative to the hand.
  Vec6 twist = Vec6::Zero();
  twist(0) = 0.1;
  const Vec6 damped = handWrench(hand, Vec3::Zero(), hand, twist, settings);
  EXPECT_NEAR(damped(0), -30.0 * 0.1, 1e-9);
}

TEST(ArmAdapter, HandleDisplacementInvertsThePlanner) {
  const HandleVelocityPlanner planner;
  for (const Vec3& twist : {Vec3(0.2, -0.1, 0.3), Vec3(-0.5, 0.0, 0.05), Vec3(0.01, 0.3, -0.6)}) {
    const Vec3 d = handleDisplacementForTwist(twist, planner);
    EXPECT_LT((planner.twist(d) - twist).norm(), 1e-9);
  }
  EXPECT_EQ(handleDisplacementForTwist(Vec3::Zero(), planner), Vec3::Zero());
}

TEST(ArmOperator, PushesTheHandleOffThePivotToDrive) {
  // Locomotion first: the base goal lies ahead, so the hand pushes the handle forward (+x of
  // the leader root, which is the base's forward) and drives the base.
  const DeviceKnowledge device;
  const SceneLayout layout = pathTrackingLayout();
  KinematicRig rig(InterfaceKind::kArm, layout, device);
  auto op = makePathTrackingOperator(InterfaceKind::kArm, OperatorSettings{}, device, layout);
  const Vec3 pivot = rig.truth().handle.p;
  for (int k = 0; k < 3000; ++k) rig.step(op->act(rig.truth()));
  const Vec3 off = rig.truth().leader_root.R.transpose() * (rig.truth().handle.p - pivot);
  EXPECT_GT(off.x(), device.handle_planner.dead_zone.x());
  EXPECT_GT(rig.truth().base_pose.x() - layout.base_start.x(), 0.2);
}

TEST(OperatorCore, GoalsFromThePlanCarryTheAimOffOnce) {
  // A position device whose tip sits a constant offset off the hand's plan (a mapping error):
  // the operator's visual correction converges to that offset, and every moveTo() goal is aimed
  // off by it. A goal derived from the plan itself (the target-selection dip straight down, the
  // lift) must start from intended(), or it is aimed off twice.
  OperatorSettings s;
  s.motion_noise_gain = 0.0;
  s.motion_noise_floor = 0.0;
  s.perception_noise = 0.0;
  s.tremor_amplitude = 0.0;
  const DeviceKnowledge device;
  OperatorCore core(InterfaceKind::kArm, s, device, targetSelectionLayout());
  const Vec3 offset(0.02, -0.015, 0.005);  // plan − tip
  const Vec3 start(0.7, 0.1, 0.63);
  const Vec3 goal(0.72, 0.05, 0.63);
  WorldTruth truth;
  truth.follower_tip.p = start;
  bool begun = false;
  auto tick = [&](double t, bool move, const Vec3& target) {
    truth.time = t;
    if (begun) truth.follower_tip.p = core.plan().position() - offset;
    if (core.perceive(truth)) {
      if (!begun) {
        core.begin(TaskSpace::kTip);
        begun = true;
      } else if (move) {
        core.moveTo(target);
      }
    }
    core.actuate(truth);
  };
  int k = 0;
  for (; k < 6000; ++k) tick(1e-3 * k, true, goal);
  EXPECT_LT((core.correction() - offset).norm(), 1e-3);
  EXPECT_LT((core.plan().position() - (goal + offset)).norm(), 2e-3);
  EXPECT_LT((core.intended() - goal).norm(), 2e-3);
  // Dip straight down from where the hand means to be: x, y stay at goal + offset.
  const Vec3 down = core.intended() - Vec3(0.0, 0.0, 0.04);
  core.moveTo(down);
  for (const int end = k + 1500; k < end; ++k) tick(1e-3 * k, false, down);
  EXPECT_LT((core.plan().position() - (down + core.correction())).norm(), 2e-3);
  EXPECT_LT((core.plan().position().head<2>() - (goal + offset).head<2>()).norm(), 2e-3);
}

TEST(OperatorCore, EachDeviceHasItsLag) {
  // The handle trails the hand that pulls it (leader inertia and joint damping behind a
  // compliant grasp); the mouse's moving average delays its rate.
  const DeviceKnowledge device;
  const SceneLayout layout = targetSelectionLayout();
  const OperatorCore arm(InterfaceKind::kArm, OperatorSettings{}, device, layout);
  const OperatorCore mouse(InterfaceKind::kMouse, OperatorSettings{}, device, layout);
  EXPECT_GT(arm.deviceLag(), 0.0);
  EXPECT_DOUBLE_EQ(arm.deviceLag(), device.handle_lag);
  EXPECT_DOUBLE_EQ(mouse.deviceLag(),
                   (0.5 * (device.mouse_axes.window - 1) + 1.0) / kMouseSampleRate);
}

TEST(Operator, ActIsAllocationFree) {
  for (const InterfaceKind kind : {InterfaceKind::kArm, InterfaceKind::kMouse}) {
    const DeviceKnowledge device;
    const SceneLayout path_layout = pathTrackingLayout();
    const SceneLayout target_layout = targetSelectionLayout();
    Conveyor conveyor(target_layout.conveyor);
    KinematicRig path_rig(kind, path_layout, device);
    KinematicRig target_rig(kind, target_layout, device);
    auto path = makePathTrackingOperator(kind, OperatorSettings{}, device, path_layout);
    auto target =
        makeTargetSelectionOperator(kind, OperatorSettings{}, device, target_layout, conveyor);
    std::size_t allocations = 0;
    for (int k = 0; k < 10000; ++k) {
      conveyor.update(target_rig.truth().time);
      OperatorAction a;
      OperatorAction b;
      {
        teleloco::test::AllocationGuard guard;
        a = path->act(path_rig.truth());
        b = target->act(target_rig.truth());
        allocations += guard.count();
      }
      path_rig.step(a);
      target_rig.step(b);
    }
    EXPECT_EQ(allocations, 0U);
  }
}

}  // namespace
}  // namespace teleloco::sim
