#include "control/interfaces/arm_teleoperation.h"

namespace teleloco {

void ArmTeleoperation::update(const Data& leader, const ModeRequest& keys,
                              const Pose& follower_tip, double dt) {
  const ModeChange change = modes_.update(keys);
  if (change.entered_manipulation) map_.anchor(follower_tip, leader.oMtip);
  leader_.update(leader, modes_.control(), pivot_, dt);
  if (modes_.control() == ControlMode::kLocomotion) {
    base_twist_ = planner_.twist(leader.oMtip.p - pivot_.pose.p);
  } else {
    base_twist_.setZero();
    map_.update(leader.oMtip);
  }
}

}  // namespace teleloco
