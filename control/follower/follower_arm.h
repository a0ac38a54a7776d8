#pragma once
/// @file follower_arm.h
/// The follower arm's whole control chain per tick (paper Sec. II-E): the HQP stack gives q̇*,
/// which is integrated into the joint reference q_d of the joint impedance controller with
/// gravity and Coriolis compensation. q_d stays within max_joint_lag of the measured q (no
/// wind-up when the arm is blocked), and the HQP's acceleration bound starts from the velocity
/// q_d realised, so q̇* does not wind up either. Holding (the robot's safe state, a link past T1,
/// before the operator engages) freezes q_d so the arm holds its pose under impedance; while the
/// operator drives the base the robot holds the tip's reference instead, and the stack keeps the
/// tip on it.

#include <cstdint>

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
      : stack_(model, stack), reference_(model, impedance.max_joint_lag), impedance_(model, impedance) {}

  /// Re-anchors at the measured state (start-up, after a fault): q_d = q, q̇* = 0, the torque
  /// rate limit starts from tau.
  void reset(const VecN& q, const VecN& tau);

  /// One tick. data: updateModel at the measured (q, q̇), at least modelParts(). hold: keep q_d (no HQP motion; q_d
  /// only follows the arm if it is pushed further than max_joint_lag from it). dt [s]: the
  /// tick's step, used alike by the HQP's box and manipulability rows and by the integration
  /// of q_d. Returns the joint torque command [N·m]. Allocation-free, bounded.
  const VecN& update(const Data& data, const TipReference& reference, bool hold, double dt);

  void setTaskEnabled(TaskKind kind, bool enabled) { stack_.setEnabled(kind, enabled); }
  /// What update() reads of the model update (its stack's parts): pass it to updateModel.
  ModelParts modelParts() const { return stack_.modelParts(); }

  const VecN& velocityCommand() const { return qd_star_; }       ///< q̇* [rad/s]
  const VecN& jointReference() const { return reference_.position(); }  ///< q_d [rad]
  /// q̇_d [rad/s], the impedance's velocity reference: q̇* unless a bound held q_d this tick.
  const VecN& jointReferenceVelocity() const { return reference_.velocity(); }
  /// Joints whose q_d was held within max_joint_lag of the measured q this tick (telemetry:
  /// 0 while the arm tracks; > 0 when it is blocked or pushed).
  int referenceBounded() const { return reference_.laggingJoints(); }
  /// Ticks since construction on which referenceBounded() was > 0.
  std::uint64_t referenceBoundedTicks() const { return reference_bounded_ticks_; }
  /// The torque safety stage, for its counters (non-finite, effort- and rate-limited ticks).
  const TorqueSafety& torqueSafety() const { return impedance_.safety(); }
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
  std::uint64_t reference_bounded_ticks_ = 0;
};

}  // namespace teleloco
