#include "firmware/sim/experiment_rig.h"

#include <stdexcept>
#include <string>

#include "control/model/kinematics.h"

namespace teleloco::simrun {
namespace {

sim::WorldSettings worldSettings(const sim::SceneLayout& layout, const exec::TeleopSettings& t, bool with_leader) {
  sim::WorldSettings w;
  w.geometry = t.robot.geometry;
  w.base_start = layout.base_start;
  w.arm_mount = layout.arm_mount;
  w.follower_q0 = layout.follower_q0;
  w.with_leader = with_leader;
  w.leader_root = layout.leader_root;
  w.leader_q0 = layout.leader_q0;
  return w;
}

sim::DeviceKnowledge deviceKnowledge(const exec::TeleopSettings& t) {
  sim::DeviceKnowledge k;
  k.mouse_axes = t.station.mouse_axes;
  k.mouse_mapping = t.station.mouse_mapping;
  k.handle_planner = t.station.handle_planner;
  k.alignment = t.station.alignment;
  k.scale = t.station.scale;
  return k;
}

}  // namespace

double defaultTimeLimit(Experiment experiment) {
  return experiment == Experiment::kPathTracking ? 240.0 : 62.0;
}

exec::TeleopSettings sceneSettings(const Model& model, const sim::SceneLayout& layout,
                                   exec::OperatorInterface interface, bool manipulability) {
  exec::TeleopSettings t;
  t.station.interface = interface;
  t.robot.manipulability = manipulability;
  // The leader's pivot is its tip at the stand's ergonomic posture, and that posture is the
  // nullspace target (eq. 3).
  Data data;
  forwardKinematics(model, data, layout.leader_q0);
  t.station.pivot.pose = data.oMtip;
  t.station.leader_impedance.nullspace_posture = layout.leader_q0;
  t.robot.base_start = layout.base_start;
  return t;
}

sim::SceneLayout ExperimentRig::layoutFor(const ExperimentOptions& options) {
  const bool path = options.experiment == Experiment::kPathTracking;
  sim::SceneLayout layout = path ? sim::pathTrackingLayout() : sim::targetSelectionLayout();
  // A shorter approach: the base starts on the line to its goal, closer by the scale, and turned
  // by the scale's share of its heading error (at a small scale it starts parked at the table).
  const Vec3 goal = layout.table.base_goal;
  layout.base_start = goal + options.length.approach_scale * (layout.base_start - goal);
  return layout;
}

ExperimentRig::ExperimentRig(const Model& model, const ExperimentOptions& options,
                             const exec::TeleopSettings& settings)
    : layout_(layoutFor(options)) {
  if (const char* problem = validate(options.length); *problem != '\0') throw std::invalid_argument(problem);
  const bool path = options.experiment == Experiment::kPathTracking;
  const bool arm = options.interface == exec::OperatorInterface::kArm;
  world_ = std::make_unique<sim::World>(model, worldSettings(layout_, settings, arm));
  if (arm) {
    keys_ = std::make_unique<sim::SimKeyboard>();
  } else {
    mouse_ = std::make_unique<sim::SimMouse>();
  }
  sim::OperatorSettings human;
  human.seed = options.seed;
  human.draw_turns = options.length.path_turns;
  human.trial_duration = options.length.target_seconds;
  const sim::InterfaceKind kind = arm ? sim::InterfaceKind::kArm : sim::InterfaceKind::kMouse;
  conveyor_ = std::make_unique<sim::Conveyor>(layout_.conveyor);
  const sim::DeviceKnowledge knowledge = deviceKnowledge(settings);
  operator_ = path ? sim::makePathTrackingOperator(kind, human, knowledge, layout_)
                   : sim::makeTargetSelectionOperator(kind, human, knowledge, layout_, *conveyor_);
  time_limit_ = options.time_limit > 0.0 ? options.time_limit : defaultTimeLimit(options.experiment);
  experiment_ = std::make_unique<SimExperiment>(model, *world_, options.experiment, layout_, *conveyor_, *operator_,
                                                mouse_.get(), keys_.get(), time_limit_, options.length);
}

}  // namespace teleloco::simrun
