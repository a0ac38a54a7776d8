#include "sim_hal/operator/operator_core.h"

#include <cmath>
#include <numbers>

namespace teleloco::sim {

namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

PlanLimits tipLimits(const OperatorSettings& s) {
  return {Vec3::Constant(s.hand_speed), Vec3::Constant(s.hand_accel), s.min_segment};
}

PlanLimits baseLimits(const OperatorSettings& s) {
  return {s.drive_speed, s.drive_accel, s.min_segment};
}

}  // namespace

OperatorCore::OperatorCore(InterfaceKind kind, const OperatorSettings& settings,
                           const DeviceKnowledge& device, const SceneLayout& layout)
    : kind_(kind),
      settings_(settings),
      device_(device),
      noise_(settings.seed, settings.tremor_frequency, settings.tremor_amplitude),
      perception_(settings.reaction_delay),
      tip_plan_(tipLimits(settings)),
      base_plan_(baseLimits(settings)),
      arm_(settings, device, layout.leader_root),
      mouse_(device) {}

bool OperatorCore::perceive(const WorldTruth& truth) {
  now_ = truth.time;
  perception_.push(truth);
  if (!started_) {
    started_ = true;
    next_look_ = now_;
  }
  if (now_ + 1e-9 < next_look_) return false;
  next_look_ += settings_.replan_period;
  if (next_look_ <= now_) next_look_ = now_ + settings_.replan_period;  // ticks were skipped
  percept_ =
      perception_.look(now_, noise_, settings_.perception_noise, settings_.perception_noise_yaw);
  measureOffset();
  return true;
}

Vec3 OperatorCore::perceivedState(TaskSpace space) const {
  if (space == TaskSpace::kTip) return percept_.tip;
  Vec3 base = percept_.base;
  if (space_ == TaskSpace::kBase && active_) {
    const double plan_yaw = base_plan_.position().z();
    base.z() = plan_yaw + wrapAngle(base.z() - plan_yaw);
  }
  return base;
}

void OperatorCore::begin(TaskSpace space) {
  space_ = space;
  active_ = true;
  space_start_ = now_;
  correction_.setZero();
  seen_offset_.setZero();
  activePlan().reset(perceivedState(space), now_);
  if (space == TaskSpace::kTip) arm_.anchor(tip_plan_.position());
}

double OperatorCore::deviceLag() const {
  if (kind_ == InterfaceKind::kArm) return device_.handle_lag;
  return (0.5 * (device_.mouse_axes.window - 1) + 1.0) / kMouseSampleRate;
}

bool OperatorCore::positionDevice() const {
  // The leader arm in manipulation is a position device (the tip follows the handle, eq. 4);
  // the mouse in either mode and the arm in locomotion are rate devices.
  return kind_ == InterfaceKind::kArm && space_ == TaskSpace::kTip;
}

void OperatorCore::measureOffset() {
  // Visual feedback, delay-matched: where the plan was when the seen state was true, against
  // that state — the mismatch the device leaves (mapping, lag, dead band, an axis it dropped,
  // saturation), free of the reaction delay's own feedback.
  seen_offset_.setZero();
  if (!active_ || plan_history_.empty()) return;
  if (percept_.time < space_start_ || plan_history_.timeAt(percept_.time) < space_start_ - 1e-9) {
    return;
  }
  seen_offset_ = plan_history_.at(percept_.time) - perceivedState(space_);
  if (space_ == TaskSpace::kBase) seen_offset_.z() = wrapAngle(seen_offset_.z());
}

void OperatorCore::moveTo(const Vec3& goal, const Vec3& goal_velocity, double min_duration) {
  if (!active_) return;
  HandPlanner& plan = activePlan();
  plan.advance(now_);
  // With a position device the operator aims off by the mismatch it sees (a fraction per
  // look, so it integrates); with a rate device it pushes against it instead (actuate()).
  if (positionDevice()) {
    correction_ += settings_.correction_gain * (seen_offset_ - correction_);
    correction_ =
        correction_.cwiseMax(-settings_.correction_max).cwiseMin(settings_.correction_max);
  }
  Vec3 target = goal + correction_;
  const double sigma = settings_.motion_noise_gain * (target - plan.position()).norm() +
                       settings_.motion_noise_floor;
  target += sigma * noise_.gaussian3();
  plan.replan(now_, target, goal_velocity, min_duration);
}

void OperatorCore::rest() {
  active_ = false;
  correction_.setZero();
}

void OperatorCore::pressSwitchTo(ControlMode mode) {
  press_mode_ = mode;
  press_until_ = now_ + settings_.key_hold;
  busy_until_ = press_until_ + settings_.switch_pause;
}

const OperatorAction& OperatorCore::actuate(const WorldTruth& truth) {
  HandCommand command;
  command.active = active_;
  command.manipulation = space_ == TaskSpace::kTip;
  if (active_) {
    HandPlanner& plan = activePlan();
    plan.advance(now_);
    command.position = plan.position();
    command.velocity = plan.velocity();
    // Rate control: the plan's rate, plus a push proportional to the mismatch seen.
    if (!positionDevice()) command.velocity += settings_.rate_feedback_gain * seen_offset_;
  }
  command.tremor = noise_.tremor(now_);

  const bool pressing = now_ < press_until_;
  action_.keys_held = 0;
  action_.mouse_buttons = {false, false};
  if (kind_ == InterfaceKind::kArm) {
    if (pressing) {
      action_.keys_held =
          press_mode_ == ControlMode::kManipulation ? kKeySelectManipulation : kKeySelectLocomotion;
    }
    action_.mouse_axes = {};
    action_.hand_wrench = arm_.update(command, percept_.base.z(), truth);
  } else {
    action_.mouse_buttons[0] = pressing;  // the control-mode toggle
    action_.mouse_axes = mouse_.update(command, percept_.tip_R, percept_.base.z());
    action_.hand_wrench.setZero();
  }
  plan_history_.push(now_, command.position);
  return action_;
}

}  // namespace teleloco::sim
