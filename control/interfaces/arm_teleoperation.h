#pragma once
/// @file arm_teleoperation.h
/// User interface II end to end, once per tick: keys select the mode; in locomotion the leader
/// holds the handle around the pivot (eqs. 2–3) and the handle's displacement drives the base;
/// in manipulation the leader is free (g + C q̇) and the handle drives the follower's tip
/// (eq. 4). Switches are bumpless: the leader's torque blends between the two laws over the
/// ramp time, entering manipulation anchors the reference at the follower's current tip, and the base's
/// desired twist drops to zero outside locomotion for the base limiter to ramp down.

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

  /// leader: its model data at the measured state (with C and C_X); keys: this tick's requests;
  /// follower_tip: the follower's tip pose now (for anchoring).
  void update(const Data& leader, const ModeRequest& keys, const Pose& follower_tip, double dt);

  /// Start-up: the follower reference starts at the follower's tip, the handle's pose now is the
  /// origin of its increments (so a system starting in locomotion sends a reference that holds).
  void anchor(const Pose& follower_tip, const Pose& handle) { map_.anchor(follower_tip, handle); }

  const ModeManager& modes() const { return modes_; }
  const VecN& leaderTorque() const { return leader_.torque(); }
  const Vec3& baseTwist() const { return base_twist_; }
  const Pose& reference() const { return map_.reference(); }

 private:
  ModeManager modes_;
  LeaderArmController leader_;
  HandleVelocityPlanner planner_;
  PivotReference pivot_;
  HandleToFollower map_;
  Vec3 base_twist_ = Vec3::Zero();
};

}  // namespace teleloco
