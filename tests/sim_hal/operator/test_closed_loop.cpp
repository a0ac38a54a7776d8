// Closed-loop smoke runs against the kinematic stand-in: the operator completes both
// experiments with both interfaces, and the referees score them.
#include <gtest/gtest.h>

#include <cstdio>

#include "kinematic_standin.h"
#include "sim_hal/operator/path_tracking_referee.h"
#include "sim_hal/operator/target_selection_referee.h"

namespace teleloco::sim {
namespace {

using test::KinematicRig;

const char* name(InterfaceKind kind) { return kind == InterfaceKind::kArm ? "arm" : "mouse"; }

class ClosedLoop : public ::testing::TestWithParam<InterfaceKind> {};

TEST_P(ClosedLoop, PathTrackingIsCompleted) {
  const InterfaceKind kind = GetParam();
  const DeviceKnowledge device;
  const SceneLayout layout = pathTrackingLayout();
  KinematicRig rig(kind, layout, device);
  auto op = makePathTrackingOperator(kind, OperatorSettings{}, device, layout);
  PathTrackingReferee referee(layout.table.path);
  while (!op->finished() && rig.truth().time < 250.0) {
    rig.step(op->act(rig.truth()));
    referee.observe(rig.truth(), 0.08, 1e-3);
  }
  const Vec3 parked = rig.truth().base_pose - layout.table.base_goal;
  std::printf(
      "[%s] finished %d done %d t_task %.1f t_draw %.1f turns %.2f e_rms %.4f e_mean %.4f "
      "e_std %.4f parked (%.3f %.3f %.3f)\n",
      name(kind), op->finished(), referee.done(), referee.taskTime(), referee.drawTime(),
      referee.turns(), referee.metrics().rms(), referee.metrics().mean(),
      referee.metrics().standardDeviation(), parked.x(), parked.y(), parked.z());
  EXPECT_TRUE(op->finished());
  EXPECT_TRUE(referee.done());
  EXPECT_LT(parked.head<2>().norm(), 0.06);
  EXPECT_LT(referee.metrics().rms(), kind == InterfaceKind::kArm ? 0.02 : 0.06);
}

TEST_P(ClosedLoop, TargetSelectionScores) {
  const InterfaceKind kind = GetParam();
  const DeviceKnowledge device;
  const SceneLayout layout = targetSelectionLayout();
  Conveyor conveyor(layout.conveyor);
  KinematicRig rig(kind, layout, device);
  auto op = makeTargetSelectionOperator(kind, OperatorSettings{}, device, layout, conveyor);
  TargetSelectionReferee referee(conveyor);
  while (!referee.done()) {
    referee.observe(rig.truth());
    rig.step(op->act(rig.truth()));
  }
  const TargetScore& s = referee.score();
  std::printf("[%s] red %d yellow %d green %d wrong %d score %d\n", name(kind), s.red, s.yellow,
              s.green, s.wrong, s.score());
  EXPECT_GT(s.red + s.yellow + s.green, 3);
  EXPECT_GT(s.score(), 0);
}

INSTANTIATE_TEST_SUITE_P(BothInterfaces, ClosedLoop,
                         ::testing::Values(InterfaceKind::kArm, InterfaceKind::kMouse));

}  // namespace
}  // namespace teleloco::sim
