#pragma once
/// @file ode_arm.h
/// One serial arm of the Model built as ODE bodies and hinges. Each body's ODE reference point
/// is its link's centre of mass and its orientation the link frame's, as ODE requires.
///
/// ODE measures a hinge angle from the configuration at which its axis was set and wraps it to
/// (−π, π]; the Panda's joint 6 spans 3.77 rad. So the hinges are made with every body at the
/// mid-range configuration q_mid and q = q_mid + hinge angle: every range is shorter than 2π,
/// so q − q_mid never wraps.

#include <array>

#include <ode/ode.h>

#include "control/model/model.h"

namespace teleloco::sim {

class OdeArm {
 public:
  /// Builds the arm in `world`. root_body: the body the arm's root is bolted to, or nullptr for
  /// the static environment; root: the arm's root frame in W at build time; q0 [rad]: the
  /// initial configuration (validated by the caller). The model must outlive the arm.
  void build(dWorldID world, const Model& model, dBodyID root_body, const Pose& root,
             const VecN& q0);

  /// Adds this step's joint torques to the bodies: the command clamped to ±τmax [N·m] plus the
  /// model's viscous damping −d·q̇ at the current q̇. Call before each dWorldStep.
  void applyTorque(const VecN& tau);
  /// Reads q and q̇ from the hinges; call after each dWorldStep.
  void readState();

  const VecN& q() const { return q_; }
  const VecN& qd() const { return qd_; }
  /// The torque the last applyTorque() commanded (clamped, without the damping) [N·m].
  const VecN& torque() const { return tau_; }
  /// The tip frame (last link ∘ last_to_tip) in W, from the ODE body.
  Pose tipPose() const;
  /// The tip's (v, ω) in W [m/s, rad/s]; v at the tip origin.
  Vec6 tipTwist() const;
  dBodyID lastBody() const { return bodies_[kDof - 1]; }
  dBodyID body(int i) const { return bodies_[static_cast<std::size_t>(i)]; }

 private:
  /// Places every body (CoM position, link orientation) at configuration q under `root`.
  void place(const Pose& root, const VecN& q, bool zero_velocity);
  Pose linkPose(int i) const;

  const Model* model_ = nullptr;
  std::array<dBodyID, kDof> bodies_{};
  std::array<dJointID, kDof> joints_{};
  VecN q_mid_ = VecN::Zero();
  VecN q_ = VecN::Zero();
  VecN qd_ = VecN::Zero();
  VecN tau_ = VecN::Zero();
};

/// ODE's row-major 3×4 rotation storage from and to Eigen.
void toOde(const Mat3& R, dMatrix3 out);
Mat3 fromOde(const dReal* R);

}  // namespace teleloco::sim
