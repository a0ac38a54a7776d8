#pragma once
/// @file mouse_teleoperation.h
/// User interface I end to end, at the operator's station: each 50 Hz mouse sample goes through
/// the motion axis processor and becomes either the base's desired twist or an increment of the
/// follower's end-effector reference (eq. 1). The increments are composed into an offset since
/// the present anchoring: the robot applies it to the tip pose it anchored itself
/// (hal::LinkInterface::kMouse, x_ref = x_anchor · offset), so no stale pose of the follower is
/// ever needed here. Entering manipulation starts a new anchoring (the offset returns to the
/// identity); the base's desired twist drops to zero outside locomotion and the base limiter ramps
/// it down.

#include "control/interfaces/mode_manager.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"

namespace teleloco {

class MouseTeleoperation {
 public:
  /// sample_period: time between mouse samples [s] (for the reference's twist).
  MouseTeleoperation(const MotionAxisSettings& axes, const MouseMappingSettings& mapping, double sample_period,
                     ControlMode initial = ControlMode::kLocomotion)
      : modes_(initial), processor_(axes), mapping_(mapping), sample_period_(sample_period) {}

  /// One mouse sample: raw counts and the mode requests of its buttons.
  ModeChange sample(const Vec6& raw_counts, const ModeRequest& request);
  /// A new anchoring (a re-engage): the offset returns to the identity.
  void restartOffset();

  const ModeManager& modes() const { return modes_; }
  /// Desired base twist (v_x, v_y, ω_z) — feed it through BaseTwistLimiter.
  const Vec3& baseTwist() const { return base_twist_; }
  /// The composition of eq. 1's increments since the anchoring, in the anchor's tip frame.
  const Pose& offset() const { return offset_; }
  /// The last increment per sample period (v, ω), in the tip frame: eq. 7's feed-forward.
  const Vec6& twist() const { return twist_; }

 private:
  ModeManager modes_;
  MotionAxisProcessor processor_;
  MouseMappingSettings mapping_;
  double sample_period_;
  Vec3 base_twist_ = Vec3::Zero();
  Pose offset_;
  Vec6 twist_ = Vec6::Zero();
};

}  // namespace teleloco
