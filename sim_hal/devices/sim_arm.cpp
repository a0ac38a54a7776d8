#include "sim_hal/devices/sim_arm.h"

namespace teleloco::sim {

hal::Status SimArm::activate() {
  released_ = false;
  hold_.release();
  return lifecycle_.activate();
}

hal::Status SimArm::deactivate() {
  applyZero();
  return lifecycle_.deactivate();
}

void SimArm::onError() {
  applyZero();
  lifecycle_.fault();
}

hal::Status SimArm::read(hal::ArmState& state) {
  if (!lifecycle_.active()) {
    state.faults |= hal::kFaultNotActive;
    return hal::Status::kError;
  }
  plant_.sample(state.q, state.dq, state.tau_measured);
  state.stamp = clock_.now();
  // The world's millisecond, as the real arm's state ids: a gap shows the reader missed cycles.
  state.sequence = 1 + static_cast<std::uint64_t>(clock_.now() / hal::kMillisecond);
  state.faults = released_ ? hal::kFaultDriveError : hal::kFaultNone;
  return hal::Status::kOk;
}

hal::Status SimArm::write(const hal::ArmCommand& command) {
  if (!lifecycle_.active()) return hal::Status::kError;
  released_ = released_ || command.release;
  if (!released_) {
    plant_.apply(command.tau);
    return hal::Status::kOk;
  }
  // Its own holding from this step on, on its own state.
  hal::JointArray tau{};
  hold_.torque(plant_, tau);
  plant_.apply(tau);
  return hal::Status::kOk;
}

void SimArm::applyZero() { plant_.apply(hal::JointArray{}); }

}  // namespace teleloco::sim
