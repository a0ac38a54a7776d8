#pragma once
/// @file arm_plant.h
/// The simulated arm behind a device (the arm protocol's server, or the in-process SimArm), and
/// the holding it does on its own out of torque control.

#include "hal/arm.h"

namespace teleloco::sim {

/// What the arm measures, what it is told to apply, and the torque with which it holds itself.
class ArmPlant {
 public:
  virtual ~ArmPlant() = default;
  virtual void sample(hal::JointArray& q, hal::JointArray& dq, hal::JointArray& tau_measured) = 0;
  virtual void apply(const hal::JointArray& tau) = 0;
  /// The torque that holds the arm at q_hold from (q, q̇): its weight and a joint servo to q_hold.
  virtual void holdingTorque(const hal::JointArray& q, const hal::JointArray& dq, const hal::JointArray& q_hold,
                             hal::JointArray& tau) = 0;
};

/// The arm's own holding out of torque control (idle, reflex, released), as a real arm's brakes
/// or internal position hold: the plant's holding torque towards the pose where the hold began.
/// Gravity alone is not a hold: with it, a released follower in the HIL world drifted 0.6 m in
/// 20 s.
class ArmHold {
 public:
  /// This cycle's holding torque, from the plant's state; the first call after release() (or
  /// ever) takes the pose to hold.
  void torque(ArmPlant& plant, hal::JointArray& tau);
  /// Ends the hold (the arm is commanded again): the next one holds wherever the arm is then.
  void release() { engaged_ = false; }

 private:
  bool engaged_ = false;
  hal::JointArray q_hold_{};
};

}  // namespace teleloco::sim
