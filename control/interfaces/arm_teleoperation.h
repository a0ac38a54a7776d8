#pragma once
/// @file arm_teleoperation.h
/// User interface II end to end, once per tick: keys select the mode; in locomotion the leader
/// holds the handle around the pivot (eqs. 2–3) and the handle's displacement drives the base;
/// in manipulation the leader is free (g + C q̇) and the handle drives the follower's tip
/// (eq. 4). Switches are bumpless: the leader's torque blends between the two laws over the
/// ramp time, entering manipulation starts a new anchoring (the robot composes the handle's offset
/// with its own tip pose there, hal::LinkInterface::kArm), and the base's desired twist drops to
/// zero outside locomotion for the base limiter to ramp down.

#include "control/interfaces/leader_arm.h"
#include "control/interfaces/mode_manager.h"

namespace teleloco {

class ArmTeleoperation {
 public:
  ArmTeleoperation(const LeaderImpedanceSettings& impedance, const HandleVelocityPlanner& planner,
                   const PivotReference& pivot, const Mat3& alignment, double scale,
                   ControlMode initial = ControlMode::kLocomotion)
      : modes_(initial),
        leader_(impedance),
        planner_(planner),
        pivot_(pivot),
        map_(alignment, scale) {}

  /// leader: its model data at the measured state (with C and C_X); keys: this tick's requests.
  ModeChange update(const Data& leader, const ModeRequest& keys, double dt);

  /// A new anchoring (start-up, a re-engage): the handle's pose now is the offset's origin.
  void anchor(const Pose& handle) { map_.anchor(handle); }

  const ModeManager& modes() const { return modes_; }
  const VecN& leaderTorque() const { return leader_.torque(); }
  const Vec3& baseTwist() const { return base_twist_; }
  /// The handle's motion since the anchoring, arm root frame (HandleToFollower::update).
  const Pose& offset() const { return map_.offset(); }
  /// The offset's velocity (eq. 7's feed-forward), arm root frame; zero outside manipulation.
  const Vec6& twist() const { return twist_; }

 private:
  ModeManager modes_;
  LeaderArmController leader_;
  HandleVelocityPlanner planner_;
  PivotReference pivot_;
  HandleToFollower map_;
  Vec3 base_twist_ = Vec3::Zero();
  Vec6 twist_ = Vec6::Zero();
};

}  // namespace teleloco
