#pragma once
/// @file sim_base.h
/// hal::Base over the world's mecanum drive model.

#include "hal/base.h"
#include "hal/clock.h"
#include "sim_hal/world/world.h"

namespace teleloco::sim {

class SimBase final : public hal::LifecycleDevice<hal::Base> {
 public:
  SimBase(World& world, const hal::Clock& clock) : world_(world), clock_(clock) {}

  const char* name() const override { return "sim mecanum base"; }
  hal::Status deactivate() override {
    world_.setWheelCommand(WheelSpeeds::Zero());
    return lifecycle_.deactivate();
  }
  void onError() override {
    world_.setWheelCommand(WheelSpeeds::Zero());
    lifecycle_.fault();
  }

  hal::Status read(hal::BaseState& state) override {
    if (!lifecycle_.active()) {
      state.faults |= hal::kFaultNotActive;
      return hal::Status::kError;
    }
    const WheelSpeeds& w = world_.wheelSpeeds();
    for (int i = 0; i < hal::kWheels; ++i) state.wheel_velocity[std::size_t(i)] = w(i);
    state.stamp = clock_.now();
    state.faults = hal::kFaultNone;
    return hal::Status::kOk;
  }
  hal::Status write(const hal::BaseCommand& command) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    world_.setWheelCommand(Eigen::Map<const WheelSpeeds>(command.wheel_velocity.data()));
    return hal::Status::kOk;
  }

 private:
  World& world_;
  const hal::Clock& clock_;
};

}  // namespace teleloco::sim
