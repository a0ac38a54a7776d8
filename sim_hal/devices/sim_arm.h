#pragma once
/// @file sim_arm.h
/// hal::Arm over one of the world's arms (the follower or the leader), in-process and in
/// lockstep, through the same plant as the arm protocol's server (WorldArmPlant): q, q̇ and the
/// torque the world applied last step in, torque out. A released arm holds itself, as the real
/// one does out of torque control (ArmHold), until the next activate().

#include "hal/arm.h"
#include "hal/clock.h"
#include "sim_hal/devices/arm_plant.h"

namespace teleloco::sim {

enum class ArmSide : unsigned char { kFollower, kLeader };

class SimArm final : public hal::LifecycleDevice<hal::Arm> {
 public:
  SimArm(ArmPlant& plant, ArmSide side, const hal::Clock& clock) : plant_(plant), side_(side), clock_(clock) {}

  const char* name() const override { return side_ == ArmSide::kFollower ? "sim follower arm" : "sim leader arm"; }
  hal::Status activate() override;    // back in torque control after a release
  hal::Status deactivate() override;  // both also zero the torque
  void onError() override;

  /// While released the state carries kFaultDriveError: the arm is out of torque control.
  hal::Status read(hal::ArmState& state) override;
  hal::Status write(const hal::ArmCommand& command) override;
  bool released() const { return released_; }

 private:
  void applyZero();

  ArmPlant& plant_;
  ArmSide side_;
  const hal::Clock& clock_;
  bool released_ = false;
  ArmHold hold_;
};

}  // namespace teleloco::sim
