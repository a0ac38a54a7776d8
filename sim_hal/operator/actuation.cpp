#include "sim_hal/operator/actuation.h"

#include <algorithm>
#include <cmath>

namespace teleloco::sim {

namespace {

// Below this the hand does not bother to push [% of full scale].
constexpr double kSmallestPercent = 0.5;

Vec3 worldToBase(const Vec3& velocity_world, double yaw) {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return Vec3(c * velocity_world.x() + s * velocity_world.y(),
              -s * velocity_world.x() + c * velocity_world.y(), velocity_world.z());
}

}  // namespace

double countsForPercent(double percent, double dead_band, double full_scale) {
  if (std::abs(percent) < kSmallestPercent) return 0.0;
  const double magnitude = std::min(std::abs(percent), 100.0);
  const double raw = dead_band + magnitude * (100.0 - dead_band) / 100.0;
  return std::copysign(raw / 100.0 * full_scale, percent);
}

std::array<double, 6> mouseCountsForTipVelocity(const Vec3& v_world, const Mat3& R_ee,
                                                const DeviceKnowledge& device) {
  // Eq. 1 moves the reference along the EE's own axes by step_translation per sample at 100 %.
  const Vec3 v_ee = R_ee.transpose() * v_world;
  const double full_speed = device.mouse_mapping.step_translation * kMouseSampleRate;
  std::array<double, 6> counts{};
  for (int i = 0; i < 3; ++i) {
    counts[static_cast<std::size_t>(i)] = countsForPercent(
        100.0 * v_ee(i) / full_speed, device.mouse_axes.dead_band(i), device.mouse_axes.full_scale);
  }
  return counts;
}

std::array<double, 6> mouseCountsForBaseTwist(const Vec3& twist_base,
                                              const DeviceKnowledge& device) {
  // Locomotion reads (x, y, rz).
  const Vec3 percent = 100.0 * twist_base.cwiseQuotient(device.mouse_mapping.base_max);
  const MotionAxisSettings& axes = device.mouse_axes;
  std::array<double, 6> counts{};
  counts[0] = countsForPercent(percent.x(), axes.dead_band(0), axes.full_scale);
  counts[1] = countsForPercent(percent.y(), axes.dead_band(1), axes.full_scale);
  counts[5] = countsForPercent(percent.z(), axes.dead_band(5), axes.full_scale);
  return counts;
}

Vec3 handleDisplacementForTwist(const Vec3& twist, const HandleVelocityPlanner& planner) {
  Vec3 d = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const double fraction = std::min(std::abs(twist(i)) / planner.maximum(i), 1.0);
    if (fraction < kSmallestPercent / 100.0) continue;
    const double span = planner.full_scale(i) - planner.dead_zone(i);
    d(i) = std::copysign(planner.dead_zone(i) + fraction * span, twist(i));
  }
  return d;
}

Vec6 handWrench(const Pose& hand, const Vec3& hand_velocity, const Pose& handle,
                const Vec6& handle_twist, const OperatorSettings& s) {
  Vec6 w;
  w.head<3>() = s.hand_stiffness * (hand.p - handle.p) +
                s.hand_damping * (hand_velocity - handle_twist.head<3>());
  const Eigen::AngleAxisd rotation(hand.R * handle.R.transpose());  // handle → hand, in W
  w.tail<3>() = s.hand_rot_stiffness * rotation.angle() * rotation.axis() -
                s.hand_rot_damping * handle_twist.tail<3>();
  return w;
}

ArmAdapter::ArmAdapter(const OperatorSettings& settings, const DeviceKnowledge& device,
                       const Pose& leader_root)
    : settings_(settings), device_(device), leader_root_(leader_root) {}

void ArmAdapter::grasp(const Pose& handle) {
  hand_ = handle;
  hand_target_ = handle.p;
  pivot_ = handle.p;
  hand_velocity_.setZero();
  grasped_ = true;
}

void ArmAdapter::anchor(const Vec3& plan_tip) {
  hand_anchor_ = hand_target_;
  plan_anchor_ = plan_tip;
}

Vec6 ArmAdapter::update(const HandCommand& command, double base_yaw, const WorldTruth& now) {
  if (!grasped_) grasp(now.handle);
  Vec3 target = hand_target_;  // a resting hand in manipulation holds still
  Vec3 target_velocity = Vec3::Zero();
  const Mat3& R_root = leader_root_.R;
  if (command.active && command.manipulation) {
    // Eq. 4 inverted: the follower moves by scale·A·Δhandle (leader root frame).
    const Mat3 to_hand = R_root * device_.alignment.transpose() / device_.scale;
    target = hand_anchor_ + to_hand * (command.position - plan_anchor_);
    target_velocity = to_hand * command.velocity;
  } else if (!command.manipulation) {
    // Locomotion: a handle displacement from the pivot for the wanted base twist; the hand
    // goes further to press the leader's spring that much (resting: back to the pivot).
    Vec3 displacement = Vec3::Zero();
    if (command.active) {
      const Vec3 v_base = worldToBase(command.velocity, base_yaw);
      displacement = handleDisplacementForTwist(v_base, device_.handle_planner);
    }
    target = pivot_ + R_root * (settings_.handle_feel * displacement);
  }
  hand_target_ = target;
  hand_.p = target + command.tremor;
  hand_velocity_ = target_velocity;
  return handWrench(hand_, hand_velocity_, now.handle, now.handle_twist, settings_);
}

std::array<double, 6> MouseAdapter::update(const HandCommand& command, const Mat3& R_ee,
                                           double base_yaw) const {
  std::array<double, 6> counts{};
  if (command.active) {
    counts = command.manipulation
                 ? mouseCountsForTipVelocity(command.velocity, R_ee, device_)
                 : mouseCountsForBaseTwist(worldToBase(command.velocity, base_yaw), device_);
  }
  // The same tremor rides on the fingers pressing the cap.
  const double fs = device_.mouse_axes.full_scale;
  for (std::size_t i = 0; i < 6; ++i) {
    const double tremor = command.tremor(static_cast<Eigen::Index>(i % 3));
    counts[i] = std::clamp(counts[i] + tremor / kMouseCapTravel * fs, -fs, fs);
  }
  return counts;
}

}  // namespace teleloco::sim
