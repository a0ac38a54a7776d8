#pragma once
/// @file world_arm_plant.h
/// One of the world's arms as the plant behind an ArmServer: it measures q, q̇ and the applied
/// torque, takes torque commands, and holds itself against gravity with the controller's own
/// model (the world's joints add their viscous damping).

#include "control/model/data.h"
#include "control/model/model.h"
#include "sim_hal/devices/arm_server.h"
#include "sim_hal/devices/sim_arm.h"
#include "sim_hal/world/world.h"

namespace teleloco::sim {

class WorldArmPlant final : public ArmPlant {
 public:
  WorldArmPlant(World& world, const Model& model, ArmSide side) : world_(world), model_(model), side_(side) {}

  void sample(hal::JointArray& q, hal::JointArray& dq, hal::JointArray& tau_measured) override;
  void apply(const hal::JointArray& tau) override;
  void holdingTorque(const hal::JointArray& q, hal::JointArray& tau) override;

 private:
  World& world_;
  const Model& model_;
  ArmSide side_;
  Data data_;
};

}  // namespace teleloco::sim
