#pragma once
/// @file follower_arm.h
/// The follower arm's whole control chain per tick (paper Sec. II-E): the HQP stack gives q̇*,
/// which is integrated into the joint reference q_d of the joint impedance controller with
/// gravity and Coriolis compensation. Holding (the safe state, or while the operator drives the
/// base) freezes q_d so the arm holds its pose under impedance.

#include "control/follower/joint_impedance.h"
#include "control/hqp/stack.h"

namespace teleloco {

enum class FollowerFault : unsigned char {
  kNone,
  kSolver,     ///< the HQP rejected its problem (bad data): q̇* = 0 this tick
  kTorque,     ///< the impedance command was not finite: the last safe torque is kept
};

class FollowerArm {
 public:
  /// settings must pass validate(); the model must outlive the controller.
  FollowerArm(const Model& model, const StackSettings& stack, const JointImpedanceSettings& impedance)
      : stack_(model, stack), reference_(model), impedance_(model, impedance) {}

  /// Re-anchors at the measured state (start-up, after a fault): q_d = q, q̇* = 0, the torque
  /// rate limit starts from tau.
  void reset(const VecN& q, const VecN& tau);

  /// One tick. data: updateModel at the measured (q, q̇). hold: keep q_d (no HQP motion).
  /// Returns the joint torque command [N·m]. Allocation-free, bounded.
  const VecN& update(const Data& data, const TipReference& reference, bool hold, double dt);

  void setTaskEnabled(TaskKind kind, bool enabled) { stack_.setEnabled(kind, enabled); }

  const VecN& velocityCommand() const { return qd_star_; }       ///< q̇* [rad/s]
  const VecN& jointReference() const { return reference_.position(); }  ///< q_d [rad]
  const VecN& torque() const { return impedance_.torque(); }
  const hqp::Result& solverResult() const { return *result_; }
  FollowerFault fault() const { return fault_; }

 private:
  TaskStack stack_;
  JointReference reference_;
  JointImpedanceController impedance_;
  VecN qd_star_ = VecN::Zero();
  hqp::Result held_{};
  const hqp::Result* result_ = &held_;
  FollowerFault fault_ = FollowerFault::kNone;
};

}  // namespace teleloco
