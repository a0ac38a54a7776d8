// Experiment 2's operator: drive to the table, switch to manipulation, bring the tip onto the
// circle, draw the turns at a careful pace, stop.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim_hal/operator/operator.h"
#include "sim_hal/operator/operator_core.h"

namespace teleloco::sim {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kMaxLead = 0.4;  // goal ahead of the seen tip at most [rad] (4 cm on r = 0.1)

class PathTrackingOperator final : public Operator {
 public:
  PathTrackingOperator(InterfaceKind kind, const OperatorSettings& settings,
                       const DeviceKnowledge& device, const SceneLayout& layout)
      : core_(kind, settings, device, layout), table_(layout.table) {}

  const OperatorAction& act(const WorldTruth& truth) override {
    if (core_.perceive(truth)) decide();
    return core_.actuate(truth);
  }
  bool finished() const override { return phase_ == Phase::kDone; }

 private:
  enum class Phase : unsigned char { kStart, kDrive, kSwitch, kApproach, kDraw, kDone };

  void decide() {
    const OperatorSettings& s = core_.settings();
    switch (phase_) {
      case Phase::kStart:
        core_.begin(TaskSpace::kBase);
        phase_ = Phase::kDrive;
        [[fallthrough]];
      case Phase::kDrive:
        drive(s);
        break;
      case Phase::kSwitch:
        if (!core_.busy()) {
          core_.begin(TaskSpace::kTip);
          phase_ = Phase::kApproach;
        }
        break;
      case Phase::kApproach:
        approach();
        break;
      case Phase::kDraw:
        draw(s);
        break;
      case Phase::kDone:
        break;
    }
  }

  void drive(const OperatorSettings& s) {
    const Vec3 seen = core_.perceivedState(TaskSpace::kBase);
    Vec3 goal = table_.base_goal;
    goal.z() = seen.z() + std::remainder(goal.z() - seen.z(), kTwoPi);
    const Vec3 error = goal - seen;
    const bool parked = error.head<2>().norm() < s.park_tolerance &&
                        std::abs(error.z()) < s.park_yaw_tolerance &&
                        core_.percept().base_twist.norm() < 0.02;
    if (parked) {
      core_.rest();
      core_.pressSwitchTo(ControlMode::kManipulation);
      phase_ = Phase::kSwitch;
      return;
    }
    core_.moveTo(goal);
  }

  Vec3 circlePoint(double angle) const {
    const Circle& c = table_.path;
    return c.centre + c.radius * Vec3(std::cos(angle), std::sin(angle), 0.0);
  }

  void approach() {
    const Vec3 seen = core_.perceivedState(TaskSpace::kTip);
    const Vec3 d = seen - table_.path.centre;
    const double angle = std::atan2(d.y(), d.x());
    const Vec3 goal = circlePoint(angle);
    if ((seen - goal).norm() < 0.01 && core_.plan().velocity().norm() < 0.02) {
      goal_angle_ = angle;
      seen_angle_ = angle;
      start_angle_ = angle;
      travelled_ = 0.0;
      phase_ = Phase::kDraw;
    }
    core_.moveTo(goal);
  }

  void draw(const OperatorSettings& s) {
    const Circle& c = table_.path;
    const Vec3 seen = core_.perceivedState(TaskSpace::kTip);
    const Vec3 d = seen - c.centre;
    // Turns as the operator sees them.
    const double angle = std::atan2(d.y(), d.x());
    travelled_ += std::remainder(angle - seen_angle_, kTwoPi);
    seen_angle_ = angle;
    if (travelled_ >= (s.draw_turns + 0.05) * kTwoPi) {
      core_.rest();
      phase_ = Phase::kDone;
      return;
    }
    // "As accurately and as fast as possible": the pace drops as the seen error grows.
    // Not std::hypot: glibc's differs between x86-64 and arm64 in the last bit (same_numbers.sh);
    // a millimetre-sized error cannot overflow the plain formula.
    const double radial = d.head<2>().norm() - c.radius;
    const double error = std::sqrt(radial * radial + d.z() * d.z());
    const double ratio = error / s.draw_error_ref;
    const double pace = s.draw_speed / (1.0 + ratio * ratio);
    goal_angle_ += pace * s.replan_period;
    // The goal does not run away from a tip that lags behind: the operator waits for it.
    goal_angle_ = std::min(goal_angle_, start_angle_ + travelled_ + kMaxLead);
    const double ahead = goal_angle_ + pace * s.draw_horizon;
    const Vec3 tangent(-std::sin(ahead), std::cos(ahead), 0.0);
    core_.moveTo(circlePoint(ahead), pace * c.radius * tangent, s.draw_horizon);
  }

  OperatorCore core_;
  TableScene table_;
  Phase phase_ = Phase::kStart;
  double goal_angle_ = 0.0;
  double seen_angle_ = 0.0;
  double start_angle_ = 0.0;
  double travelled_ = 0.0;
};

}  // namespace

std::unique_ptr<Operator> makePathTrackingOperator(InterfaceKind kind,
                                                   const OperatorSettings& settings,
                                                   const DeviceKnowledge& device,
                                                   const SceneLayout& layout) {
  return std::make_unique<PathTrackingOperator>(kind, settings, device, layout);
}

}  // namespace teleloco::sim
