#pragma once
/// @file sim_arm.h
/// hal::Arm over one of the world's arms (the follower or the leader). The measured torque is
/// the torque the world applied last step.

#include "hal/arm.h"
#include "hal/clock.h"
#include "sim_hal/world/world.h"

namespace teleloco::sim {

enum class ArmSide : unsigned char { kFollower, kLeader };

class SimArm final : public hal::LifecycleDevice<hal::Arm> {
 public:
  SimArm(World& world, ArmSide side, const hal::Clock& clock)
      : world_(world), side_(side), clock_(clock) {}

  const char* name() const override { return side_ == ArmSide::kFollower ? "sim follower arm" : "sim leader arm"; }
  hal::Status deactivate() override;  // both also zero the torque
  void onError() override;

  hal::Status read(hal::ArmState& state) override;
  hal::Status write(const hal::ArmCommand& command) override;

 private:
  void applyTorque(const VecN& tau);

  World& world_;
  ArmSide side_;
  const hal::Clock& clock_;
};

}  // namespace teleloco::sim
