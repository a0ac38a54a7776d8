#include "control/interfaces/mouse_teleoperation.h"

namespace teleloco {

void MouseTeleoperation::sample(const Vec6& raw_counts, const ModeRequest& request,
                                const Pose& follower_tip) {
  const ModeChange change = modes_.update(request);
  if (change.entered_manipulation) reference_ = follower_tip;  // no jump in the reference
  const Vec6& dx = processor_.update(raw_counts, modes_.control(), modes_.motion());
  if (modes_.control() == ControlMode::kLocomotion) {
    base_twist_ = baseTwistFromMouse(dx, mapping_);
  } else {
    base_twist_.setZero();
    reference_ = reference_ * endEffectorIncrement(dx, mapping_);  // eq. 1
  }
}

}  // namespace teleloco
