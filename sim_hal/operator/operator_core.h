#pragma once
/// @file operator_core.h
/// The pipeline both experiments' operators share: perception (delayed truth, a noisy look at
/// every replan) → the experiment's decision (it calls moveTo / rest / pressSwitchTo at a look)
/// → the intermittent minimum-jerk hand plan, corrected by what the operator sees → the
/// interface's actuation adapter. Everything is preallocated; a tick allocates nothing.

#include "control/interfaces/modes.h"
#include "sim_hal/operator/actuation.h"
#include "sim_hal/operator/human_noise.h"
#include "sim_hal/operator/min_jerk.h"
#include "sim_hal/operator/perception.h"

namespace teleloco::sim {

/// What the hand's plan describes: the base pose (x, y, yaw in W) or the tip position (W).
enum class TaskSpace : unsigned char { kBase, kTip };

class OperatorCore {
 public:
  OperatorCore(InterfaceKind kind, const OperatorSettings& settings, const DeviceKnowledge& device,
               const SceneLayout& layout);

  /// Start of a tick: records the truth. True on a look (every replan_period), when percept()
  /// is refreshed and the decision may replan.
  bool perceive(const WorldTruth& truth);
  /// End of a tick: the plan at this time through the adapter.
  const OperatorAction& actuate(const WorldTruth& truth);

  /// The plan starts in a space, at rest at the perceived state; the hand goes active.
  void begin(TaskSpace space);
  /// A new sub-movement towards goal (arriving with goal_velocity), perturbed by
  /// signal-dependent motion noise (and, on a position device, aimed off by the visual
  /// correction).
  void moveTo(const Vec3& goal, const Vec3& goal_velocity = Vec3::Zero(),
              double min_duration = 0.0);
  /// Hands at rest: no deflection, the handle held still.
  void rest();
  /// Presses the key (arm) or button (mouse) that switches to `mode`; busy() meanwhile.
  void pressSwitchTo(ControlMode mode);
  bool busy() const { return now_ < busy_until_; }

  /// The lag a trained user expects of its device between hand and reference [s]: the mouse's
  /// moving average (half its window at the 50 Hz sampling, plus a sample); the leader's handle
  /// behind the hand that pulls it (DeviceKnowledge::handle_lag) for the arm.
  double deviceLag() const;
  double now() const { return now_; }
  const Percept& percept() const { return percept_; }
  /// Perceived state in a space (base yaw unwrapped next to the plan's).
  Vec3 perceivedState(TaskSpace space) const;
  const DelayedPerception& perception() const { return perception_; }
  const HandPlanner& plan() const { return space_ == TaskSpace::kTip ? tip_plan_ : base_plan_; }
  TaskSpace space() const { return space_; }
  bool active() const { return active_; }
  const Vec3& correction() const { return correction_; }
  /// The goal the plan's current position stands for: the plan less the aim-off it carries.
  /// moveTo() adds the correction to every goal, so a goal derived from the plan (straight down
  /// from here, back up) must start from this, or the aim-off is counted twice.
  Vec3 intended() const { return plan().position() - correction_; }
  /// The delay-matched mismatch between the plan and the perceived state at the last look.
  const Vec3& seenOffset() const { return seen_offset_; }
  HumanNoise& noise() { return noise_; }
  const OperatorSettings& settings() const { return settings_; }
  const DeviceKnowledge& device() const { return device_; }
  InterfaceKind kind() const { return kind_; }

 private:
  bool positionDevice() const;
  void measureOffset();
  HandPlanner& activePlan() { return space_ == TaskSpace::kTip ? tip_plan_ : base_plan_; }

  InterfaceKind kind_;
  OperatorSettings settings_;
  DeviceKnowledge device_;
  HumanNoise noise_;
  DelayedPerception perception_;
  Percept percept_;
  HandPlanner tip_plan_;
  HandPlanner base_plan_;
  ArmAdapter arm_;
  MouseAdapter mouse_;
  TimedRing<Vec3, DelayedPerception::kCapacity> plan_history_;
  OperatorAction action_;
  TaskSpace space_ = TaskSpace::kBase;
  bool active_ = false;
  bool started_ = false;
  double now_ = 0.0;
  double next_look_ = 0.0;
  double space_start_ = 0.0;
  double press_until_ = -1.0;
  double busy_until_ = -1.0;
  ControlMode press_mode_ = ControlMode::kManipulation;
  Vec3 correction_ = Vec3::Zero();   // aim-off of a position device's goals
  Vec3 seen_offset_ = Vec3::Zero();  // delay-matched plan − perceived state, at the last look
};

}  // namespace teleloco::sim
