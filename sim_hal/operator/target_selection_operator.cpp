// Experiment 1's operator: switch to manipulation, then for the trial's minute choose a target
// (greedy by expected points per second, with seeded randomness), move over where it will be,
// dip to touch it as it passes, lift, choose the next.
#include <algorithm>
#include <cmath>

#include "sim_hal/operator/operator.h"
#include "sim_hal/operator/operator_core.h"

namespace teleloco::sim {

namespace {

constexpr double kTouchSeen = 0.012;   // the operator sees the touch below this height [m]
constexpr double kLiftedSeen = 0.035;  // and the tip lifted clear above this [m]
constexpr double kSettle = 0.2;        // hovering still before the dip [s]

class TargetSelectionOperator final : public Operator {
 public:
  TargetSelectionOperator(InterfaceKind kind, const OperatorSettings& settings,
                          const DeviceKnowledge& device, const SceneLayout& layout,
                          const Conveyor& conveyor)
      : core_(kind, settings, device, layout),
        conveyor_(conveyor),
        seen_(conveyor.settings()),
        window_centre_(layout.base_start.y()) {}

  const OperatorAction& act(const WorldTruth& truth) override {
    const bool look = core_.perceive(truth);
    if (look) decide();
    // The dip is timed in anticipation, not at the next look.
    if (phase_ == Phase::kMove && core_.now() >= dip_start_) startDip();
    return core_.actuate(truth);
  }
  bool finished() const override { return phase_ == Phase::kDone; }

 private:
  enum class Phase : unsigned char { kStart, kSwitch, kChoose, kMove, kDip, kLift, kDone };

  double surface() const { return conveyor_.settings().surface_height; }
  double hoverZ() const { return surface() + core_.settings().hover_height; }

  void decide() {
    const OperatorSettings& s = core_.settings();
    if (core_.now() >= s.trial_duration && phase_ != Phase::kDone) {
      core_.rest();
      phase_ = Phase::kDone;
      return;
    }
    seen_.update(core_.percept().time);  // the belt as it looked a reaction delay ago
    const double height = core_.percept().tip.z() - surface();
    switch (phase_) {
      case Phase::kStart:
        core_.rest();
        core_.pressSwitchTo(ControlMode::kManipulation);
        phase_ = Phase::kSwitch;
        break;
      case Phase::kSwitch:
        if (!core_.busy()) {
          core_.begin(TaskSpace::kTip);
          phase_ = Phase::kChoose;
          choose();
        }
        break;
      case Phase::kChoose:
        choose();
        break;
      case Phase::kMove:
        track();
        break;
      case Phase::kDip:
        if (height < kTouchSeen || core_.now() > dip_start_ + 1.5) lift();
        break;
      case Phase::kLift:
        if (height > kLiftedSeen) choose();
        break;
      case Phase::kDone:
        break;
    }
  }

  /// Where target i will be at time t, from what is seen now.
  Vec3 predicted(std::size_t i, double t) const {
    const Vec3 bias = i == target_ ? misjudged_ : Vec3::Zero();
    return seen_.targets()[i].centre + bias + conveyor_.velocity() * (t - core_.percept().time);
  }

  /// The operator's estimate of a point-to-point movement's duration (its own limits).
  double moveTime(double distance) const {
    const OperatorSettings& s = core_.settings();
    return std::max({s.min_segment, 1.875 * distance / s.hand_speed,
                     std::sqrt(5.7735 * distance / s.hand_accel)});
  }

  /// Time from the dip's start until the tip crosses the touch height: the min-jerk profile of
  /// the dip, plus the lag the operator expects of the follower and of its device.
  double dipLead() const {
    const OperatorSettings& s = core_.settings();
    const double depth = s.hover_height - s.dip_height;
    const double fraction = std::clamp((s.hover_height - 0.01) / depth, 0.0, 1.0);
    double lo = 0.0;
    double hi = 1.0;
    for (int k = 0; k < 30; ++k) {  // s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ is monotonic
      const double tau = 0.5 * (lo + hi);
      const double progress = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
      (progress < fraction ? lo : hi) = tau;
    }
    return lo * moveTime(depth) + s.dip_lead + core_.deviceLag();
  }

  bool inWindow(const Vec3& p) const {
    return std::abs(p.y() - window_centre_) <= core_.settings().reach_half_width &&
           conveyor_.onBelt(p);
  }

  void choose() {
    const OperatorSettings& s = core_.settings();
    misjudged_.setZero();
    const double now = core_.now();
    const Vec3 from = core_.plan().position();
    const double lead = dipLead();
    const double upstream_edge = window_centre_ + s.reach_half_width;
    const double speed = conveyor_.settings().speed;
    double best = 0.0;
    int best_index = -1;
    double best_touch = 0.0;
    for (std::size_t i = 0; i < Conveyor::kCapacity; ++i) {
      if (conveyor_.targets()[i].consumed || seen_.targets()[i].consumed) continue;
      // Intercept: where it will be once the hand is there, settled and dipping.
      double t_touch = now + moveTime(0.0) + kSettle + lead;
      for (int k = 0; k < 3; ++k) {
        Vec3 at = predicted(i, t_touch);
        at.z() = hoverZ();
        t_touch = now + moveTime((at - from).norm()) + kSettle + lead;
      }
      // A target still upstream of the reach is met as it enters.
      const double y_now = predicted(i, now).y();
      if (y_now > upstream_edge && speed > 0.0) {
        t_touch = std::max(t_touch, now + (y_now - upstream_edge) / speed + 0.3);
      }
      if (!inWindow(predicted(i, t_touch))) continue;
      const double radius = seen_.targets()[i].radius;
      const double p_hit = 1.0 - std::exp(-0.5 * (radius / s.aim_sigma) * (radius / s.aim_sigma));
      const double value = Conveyor::points(seen_.targets()[i].colour) * p_hit;
      const double utility =
          value / (t_touch - now) * std::exp(s.choice_noise * core_.noise().gaussian());
      if (utility > best) {
        best = utility;
        best_index = static_cast<int>(i);
        best_touch = t_touch;
      }
    }
    if (best_index < 0) {
      // Nothing reachable: wait over the upstream part of the reach.
      Vec3 wait(conveyor_.settings().belt_x, window_centre_ + 0.5 * s.reach_half_width, hoverZ());
      core_.moveTo(wait);
      phase_ = Phase::kChoose;
      return;
    }
    target_ = static_cast<std::size_t>(best_index);
    touch_time_ = best_touch;
    // How this one is misjudged, in place and in time.
    misjudged_ = s.target_noise * Vec3(core_.noise().gaussian(), core_.noise().gaussian(), 0.0);
    dip_start_ = touch_time_ - lead + s.timing_noise * core_.noise().gaussian();
    phase_ = Phase::kMove;
    track();
  }

  void track() {
    const OperatorSettings& s = core_.settings();
    if (conveyor_.targets()[target_].consumed) {  // someone else's luck: choose again
      choose();
      return;
    }
    Vec3 over = predicted(target_, touch_time_);
    over.z() = hoverZ();
    // Too far off to make it in time: give this one up.
    const double remaining = dip_start_ - core_.now();
    if (remaining < 0.5 * s.replan_period &&
        (core_.percept().tip - over).head<2>().norm() > 2.0 * seen_.targets()[target_].radius) {
      choose();
      return;
    }
    core_.moveTo(over);
  }

  void startDip() {
    // Straight down from where the hand means to be (taking plan().position() as the goal would
    // add the aim-off a second time: the dip landed off by twice the correction).
    Vec3 at = core_.intended();
    at.z() = surface() + core_.settings().dip_height;
    core_.moveTo(at);
    phase_ = Phase::kDip;
  }

  void lift() {
    const Vec3 p = core_.intended();
    core_.moveTo(Vec3(p.x(), p.y(), hoverZ()));
    phase_ = Phase::kLift;
  }

  OperatorCore core_;
  const Conveyor& conveyor_;
  Conveyor seen_;  // the belt's pattern as the operator sees it (delayed)
  double window_centre_;
  Phase phase_ = Phase::kStart;
  std::size_t target_ = 0;
  double touch_time_ = 0.0;
  Vec3 misjudged_ = Vec3::Zero();  // the chosen target's perceived position error
  double dip_start_ = 1e9;
};

}  // namespace

std::unique_ptr<Operator> makeTargetSelectionOperator(InterfaceKind kind,
                                                      const OperatorSettings& settings,
                                                      const DeviceKnowledge& device,
                                                      const SceneLayout& layout,
                                                      const Conveyor& conveyor) {
  return std::make_unique<TargetSelectionOperator>(kind, settings, device, layout, conveyor);
}

}  // namespace teleloco::sim
