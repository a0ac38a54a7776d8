#pragma once
/// @file actuation.h
/// The last stage of the operator, the only one that differs between the interfaces: how the
/// hand's plan becomes an action on the device.
/// - Arm: the hand point follows the plan mapped into the leader's space (through the known
///   alignment and scale in manipulation; as a handle displacement from the pivot, through the
///   inverse of the handle's velocity planner, in locomotion); the hand pulls the handle with a
///   spring-damper.
/// - Mouse: rate control — the cap is deflected in proportion to the plan's desired velocity in
///   the device's frame (the end-effector's own frame in manipulation, eq. 1; the base frame in
///   locomotion), saturating at full scale.
/// Both add the same hand tremor.

#include "sim_hal/operator/operator.h"

namespace teleloco::sim {

/// What the plan asks of the device this tick.
struct HandCommand {
  bool active = false;           ///< false: the hand rests (no deflection, holds the handle still)
  bool manipulation = false;     ///< task space: the tip (true) or the base pose (false)
  Vec3 position = Vec3::Zero();  ///< plan: tip [m] in W, or base x, y [m], yaw [rad] in W
  Vec3 velocity = Vec3::Zero();  ///< its rate [m/s, rad/s]
  Vec3 tremor = Vec3::Zero();    ///< the hand's tremor [m]
};

/// The mouse cap's travel at full scale, for the tremor's share of the deflection [m].
inline constexpr double kMouseCapTravel = 2.5e-3;
/// The controller samples the mouse at this rate (eq. 1's steps are per sample) [Hz].
inline constexpr double kMouseSampleRate = 50.0;

/// Counts that the motion axis processor reads back as `percent` on an axis with that dead
/// band (the inverse of MotionAxisProcessor::normalise; a trained user pushes past the band).
double countsForPercent(double percent, double dead_band, double full_scale);
/// Raw counts for a desired tip velocity v_world [m/s] in W, the end-effector's orientation R
/// (EE frame in W) as perceived; translation axes only.
std::array<double, 6> mouseCountsForTipVelocity(const Vec3& v_world, const Mat3& R_ee,
                                                const DeviceKnowledge& device);
/// Raw counts for a desired base twist (v_x, v_y [m/s], ω_z [rad/s]) in the base frame.
std::array<double, 6> mouseCountsForBaseTwist(const Vec3& twist_base,
                                              const DeviceKnowledge& device);
/// The handle displacement from the pivot (leader root frame) [m] giving a base twist in the
/// base frame (the inverse of HandleVelocityPlanner::twist).
Vec3 handleDisplacementForTwist(const Vec3& twist_base, const HandleVelocityPlanner& planner);
/// The hand-handle spring-damper: force at the handle origin and torque, W.
Vec6 handWrench(const Pose& hand, const Vec3& hand_velocity, const Pose& handle,
                const Vec6& handle_twist, const OperatorSettings& settings);

class ArmAdapter {
 public:
  ArmAdapter(const OperatorSettings& settings, const DeviceKnowledge& device,
             const Pose& leader_root);
  /// First touch: the hand takes the handle where it is; that is the pivot (the leader holds
  /// its handle there in locomotion) and the orientation the hand keeps.
  void grasp(const Pose& handle);
  /// Entering manipulation: the hand's position now corresponds to the plan's tip position.
  void anchor(const Vec3& plan_tip);
  /// This tick's wrench; base_yaw: the perceived heading [rad] (locomotion's frame).
  Vec6 update(const HandCommand& command, double base_yaw, const WorldTruth& now);
  const Pose& hand() const { return hand_; }

 private:
  OperatorSettings settings_;
  DeviceKnowledge device_;
  Pose leader_root_;
  Pose hand_;
  Vec3 hand_velocity_ = Vec3::Zero();
  Vec3 hand_target_ = Vec3::Zero();  // the hand without its tremor, W
  Vec3 pivot_ = Vec3::Zero();        // W
  Vec3 hand_anchor_ = Vec3::Zero();  // W
  Vec3 plan_anchor_ = Vec3::Zero();  // W
  bool grasped_ = false;
};

class MouseAdapter {
 public:
  explicit MouseAdapter(const DeviceKnowledge& device) : device_(device) {}
  /// This tick's counts; R_ee: perceived tip orientation, base_yaw: perceived heading [rad].
  std::array<double, 6> update(const HandCommand& command, const Mat3& R_ee, double base_yaw) const;

 private:
  DeviceKnowledge device_;
};

}  // namespace teleloco::sim
