#include "control/interfaces/arm_teleoperation.h"

namespace teleloco {

ModeChange ArmTeleoperation::update(const Data& leader, const ModeRequest& keys, double dt) {
  const ModeChange change = modes_.update(keys);
  if (change.entered_manipulation) map_.anchor(leader.oMtip);
  leader_.update(leader, modes_.control(), pivot_, dt);
  if (modes_.control() == ControlMode::kLocomotion) {
    base_twist_ = planner_.twist(leader.oMtip.p - pivot_.pose.p);
    twist_.setZero();
  } else {
    base_twist_.setZero();
    map_.update(leader.oMtip);
    twist_ = map_.twist(leader.tip_twist);
  }
  return change;
}

}  // namespace teleloco
