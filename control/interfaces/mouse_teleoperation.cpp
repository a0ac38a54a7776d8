#include "control/interfaces/mouse_teleoperation.h"

namespace teleloco {

ModeChange MouseTeleoperation::sample(const Vec6& raw_counts, const ModeRequest& request) {
  const ModeChange change = modes_.update(request);
  if (change.entered_manipulation) restartOffset();  // the robot anchors there: no jump
  const Vec6& dx = processor_.update(raw_counts, modes_.control(), modes_.motion());
  if (modes_.control() == ControlMode::kLocomotion) {
    base_twist_ = baseTwistFromMouse(dx, mapping_);
    twist_.setZero();
  } else {
    base_twist_.setZero();
    const Pose increment = endEffectorIncrement(dx, mapping_);  // eq. 1
    offset_ = offset_ * increment;
    // The increment's rotation vector per sample: small steps, so log(R) ≈ the axis-angle.
    const Eigen::AngleAxisd rotation(increment.R);
    twist_ << increment.p / sample_period_, rotation.axis() * (rotation.angle() / sample_period_);
  }
  return change;
}

void MouseTeleoperation::restartOffset() {
  offset_ = Pose{};
  twist_.setZero();
}

}  // namespace teleloco
