#pragma once
/// @file world_arm_plant.h
/// One of the world's arms as the plant behind an ArmServer or a SimArm: it measures q, q̇ and
/// the applied torque, takes torque commands, and holds itself with the controller's own model
/// (the world's joints add their viscous damping).

#include "control/model/data.h"
#include "control/model/model.h"
#include "sim_hal/devices/arm_plant.h"
#include "sim_hal/devices/sim_arm.h"
#include "sim_hal/world/world.h"

namespace teleloco::sim {

class WorldArmPlant final : public ArmPlant {
 public:
  WorldArmPlant(World& world, const Model& model, ArmSide side) : world_(world), model_(model), side_(side) {}

  void sample(hal::JointArray& q, hal::JointArray& dq, hal::JointArray& tau_measured) override;
  void apply(const hal::JointArray& tau) override;
  /// g(q) + H(q) (ω² (q_hold − q) − 2ω q̇): a critically damped servo of kHoldHz in the arm's own
  /// inertia, so every joint, shoulder to wrist, settles alike (fixed joint gains of a real
  /// arm's size, the vendor example's K = 600…50, D = 50…15, were unstable here at 1 kHz: the
  /// wrist joints at 2 rad/s and their torque limits within 2 s).
  void holdingTorque(const hal::JointArray& q, const hal::JointArray& dq, const hal::JointArray& q_hold,
                     hal::JointArray& tau) override;
  static constexpr double kHoldHz = 5.0;

 private:
  World& world_;
  const Model& model_;
  ArmSide side_;
  Data data_;
};

}  // namespace teleloco::sim
