#include "sim_hal/devices/sim_arm.h"

namespace teleloco::sim {

hal::Status SimArm::deactivate() {
  applyTorque(VecN::Zero());
  return lifecycle_.deactivate();
}

void SimArm::onError() {
  applyTorque(VecN::Zero());
  lifecycle_.fault();
}

hal::Status SimArm::read(hal::ArmState& state) {
  if (!lifecycle_.active()) {
    state.faults |= hal::kFaultNotActive;
    return hal::Status::kError;
  }
  const bool follower = side_ == ArmSide::kFollower;
  const VecN& q = follower ? world_.followerQ() : world_.leaderQ();
  const VecN& qd = follower ? world_.followerQd() : world_.leaderQd();
  const VecN& tau = follower ? world_.followerTorque() : world_.leaderTorque();
  for (int i = 0; i < hal::kArmJoints; ++i) {
    state.q[std::size_t(i)] = q(i);
    state.dq[std::size_t(i)] = qd(i);
    state.tau_measured[std::size_t(i)] = tau(i);
  }
  state.stamp = clock_.now();
  // The world's millisecond, as the real arm's state ids: a gap shows the reader missed cycles.
  state.sequence = 1 + static_cast<std::uint64_t>(clock_.now() / hal::kMillisecond);
  state.faults = hal::kFaultNone;
  return hal::Status::kOk;
}

hal::Status SimArm::write(const hal::ArmCommand& command) {
  if (!lifecycle_.active()) return hal::Status::kError;
  applyTorque(Eigen::Map<const VecN>(command.tau.data()));
  return hal::Status::kOk;
}

void SimArm::applyTorque(const VecN& tau) {
  if (side_ == ArmSide::kFollower) {
    world_.setFollowerTorque(tau);
  } else {
    world_.setLeaderTorque(tau);
  }
}

}  // namespace teleloco::sim
