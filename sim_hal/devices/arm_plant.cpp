#include "sim_hal/devices/arm_plant.h"

namespace teleloco::sim {

void ArmHold::torque(ArmPlant& plant, hal::JointArray& tau) {
  hal::JointArray q{}, dq{}, measured{};
  plant.sample(q, dq, measured);
  if (!engaged_) {
    q_hold_ = q;
    engaged_ = true;
  }
  plant.holdingTorque(q, dq, q_hold_, tau);
}

}  // namespace teleloco::sim
