#pragma once
/// @file leader_arm.h
/// The reconfigurable (arm) interface, user interface II (paper Sec. II-A-2).
/// Locomotion: Cartesian impedance of the leader around an ergonomic pivot x_d (eq. 2) with the
/// dynamically consistent nullspace term (eq. 3); the handle's translation from the pivot is the
/// operator's command to the base. Manipulation: zero torque with gravity and Coriolis
/// compensation, τ = g(q) + C(q, q̇) q̇; the handle's motion is the follower's reference (eq. 4).

#include "control/interfaces/modes.h"
#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

struct LeaderImpedanceSettings {
  Vec6 stiffness = (Vec6() << 400, 400, 400, 30, 30, 30).finished();  ///< K_d [N/m, N·m/rad]
  Vec6 damping = (Vec6() << 40, 40, 40, 2, 2, 2).finished();         ///< B_d [N·s/m, N·m·s/rad]
  VecN nullspace_stiffness = VecN::Constant(10.0);                  ///< K_n [N·m/rad]
  VecN nullspace_damping = VecN::Constant(1.0);                     ///< B_n [N·m·s/rad]
  VecN nullspace_posture = VecN::Zero();                            ///< q_{n,d} [rad]
  double ramp_time = 1.0;  ///< the impedance fades in (locomotion) or out (manipulation) [s]
};

/// The pivot x_d and its (optional) motion, root frame.
struct PivotReference {
  Pose pose;
  Vec6 velocity = Vec6::Zero();      ///< ẋ_d
  Vec6 acceleration = Vec6::Zero();  ///< ẍ_d
};

/// Δx = x − x_d: translation, and rotation as the rotation vector from x_d to x.
Vec6 poseError(const Pose& actual, const Pose& desired);

class LeaderArmController {
 public:
  explicit LeaderArmController(const LeaderImpedanceSettings& settings) : settings_(settings) {}

  /// One tick. A blend s moves towards 1 in locomotion and towards 0 in manipulation, over
  /// ramp_time, and
  ///   τ = g + (1 − s) C q̇ + s (Jᵀ [H_X ẍ_d + C_X ẋ_d − K_d Δx − B_d Δẋ] + N τ_n),
  /// which is eq. 2–3 at s = 1 and the zero-torque mode g + C q̇ at s = 0: no torque step at a
  /// switch either way (and none at start-up: s starts at 0). data: updateModel at the measured
  /// state plus computeCoriolisMatrix and computeOperationalCoriolis (for C_X ẋ_d).
  const VecN& update(const Data& data, ControlMode mode, const PivotReference& pivot, double dt);

  double blend() const { return blend_; }
  const VecN& torque() const { return tau_; }

 private:
  LeaderImpedanceSettings settings_;
  double blend_ = 0.0;
  VecN tau_ = VecN::Zero();
};

/// The handle's displacement from the pivot → base twist (v_x, v_y, ω_z) ("velocity planner"):
/// per axis a dead-zone, then linear to the maximum at `full_scale`, saturated beyond.
struct HandleVelocityPlanner {
  Vec3 dead_zone = Vec3::Constant(0.01);   ///< [m]
  Vec3 full_scale = Vec3::Constant(0.08);  ///< displacement giving the maximum [m]
  Vec3 maximum = operatorBaseMaximum();    ///< v_x, v_y [m/s], ω_z [rad/s]

  /// translation = x − x_d of the handle (x, y, z): z (up/down) turns the base.
  Vec3 twist(const Vec3& translation) const;
};

/// Eq. 4 at the station: the follower's end-effector motion from the leader's handle, through a
/// fixed leader-to-follower alignment and a motion scale, as an offset since the anchoring.
/// Translation follows the handle's increments (scaled); orientation follows the handle's
/// absolute orientation relative to the one at anchor(), so that entering manipulation causes no
/// jump.
class HandleToFollower {
 public:
  HandleToFollower(const Mat3& alignment, double scale) : alignment_(alignment), scale_(scale) {}

  /// A new anchoring: the handle's pose now is the origin of the offset.
  void anchor(const Pose& handle);

  /// The offset for the handle's pose this tick: Δp = s A (p_h − p_h0) (the sum of eq. 4's
  /// increments) and ΔR = A R_h R_h0ᵀ Aᵀ, both in the follower's arm root frame. The robot
  /// applies it to its own anchor: p_ref = p_anchor + Δp, R_ref = ΔR R_anchor.
  const Pose& update(const Pose& handle);
  const Pose& offset() const { return offset_; }
  /// The handle's twist (J q̇) mapped the same way: (s A v, A ω), arm root frame.
  Vec6 twist(const Vec6& handle_twist) const;

 private:
  Mat3 alignment_;
  double scale_;
  Mat3 anchor_rotation_ = Mat3::Identity();  ///< A R_h0
  Vec3 last_handle_ = Vec3::Zero();
  Pose offset_;
};

}  // namespace teleloco
