#pragma once
/// @file mouse_teleoperation.h
/// User interface I end to end: each 50 Hz mouse sample goes through the motion axis processor
/// and becomes either the base's desired twist or an increment of the follower's end-effector
/// reference (eq. 1). Switches are bumpless: entering manipulation re-anchors the reference at
/// the follower's current tip pose; entering locomotion holds it there; the base's desired
/// twist drops to zero outside locomotion and the base limiter ramps it down.

#include "control/interfaces/mode_manager.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"

namespace teleloco {

class MouseTeleoperation {
 public:
  MouseTeleoperation(const MotionAxisSettings& axes, const MouseMappingSettings& mapping,
                     const Pose& initial_tip)
      : processor_(axes), mapping_(mapping), reference_(initial_tip) {}

  /// One mouse sample: raw counts, the mode requests of its buttons, and the follower's tip
  /// pose now (world frame; for re-anchoring).
  void sample(const Vec6& raw_counts, const ModeRequest& request, const Pose& follower_tip);

  const ModeManager& modes() const { return modes_; }
  /// Desired base twist (v_x, v_y, ω_z) — feed it through BaseTwistLimiter.
  const Vec3& baseTwist() const { return base_twist_; }
  /// The follower's end-effector reference ^W T_k.
  const Pose& reference() const { return reference_; }

 private:
  ModeManager modes_;
  MotionAxisProcessor processor_;
  MouseMappingSettings mapping_;
  Vec3 base_twist_ = Vec3::Zero();
  Pose reference_;
};

}  // namespace teleloco
