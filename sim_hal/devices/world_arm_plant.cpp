#include "sim_hal/devices/world_arm_plant.h"

#include <numbers>

#include "control/model/dynamics.h"
#include "control/model/kinematics.h"

namespace teleloco::sim {
namespace {

void copy(const VecN& from, hal::JointArray& to) {
  for (int i = 0; i < kDof; ++i) to[std::size_t(i)] = from(i);
}

}  // namespace

void WorldArmPlant::sample(hal::JointArray& q, hal::JointArray& dq, hal::JointArray& tau_measured) {
  const bool follower = side_ == ArmSide::kFollower;
  copy(follower ? world_.followerQ() : world_.leaderQ(), q);
  copy(follower ? world_.followerQd() : world_.leaderQd(), dq);
  copy(follower ? world_.followerTorque() : world_.leaderTorque(), tau_measured);
}

void WorldArmPlant::apply(const hal::JointArray& tau) {
  const Eigen::Map<const VecN> torque(tau.data());
  if (side_ == ArmSide::kFollower) {
    world_.setFollowerTorque(torque);
  } else {
    world_.setLeaderTorque(torque);
  }
}

void WorldArmPlant::holdingTorque(const hal::JointArray& q, const hal::JointArray& dq,
                                  const hal::JointArray& q_hold, hal::JointArray& tau) {
  const Eigen::Map<const VecN> position(q.data()), velocity(dq.data()), hold(q_hold.data());
  forwardKinematics(model_, data_, position);
  computeGravity(model_, data_);
  computeInertiaMatrix(model_, data_);
  const double omega = 2.0 * std::numbers::pi * kHoldHz;
  const VecN servo = omega * omega * (hold - position) - 2.0 * omega * velocity;
  copy(data_.g + data_.H * servo, tau);
}

}  // namespace teleloco::sim
