#include "control/interfaces/operator_reference.h"

#include <cmath>

namespace teleloco {

const char* validate(const ReferenceBounds& bounds) {
  if (!(bounds.position > 0.0 && bounds.position <= 1.0)) return "reference bound position must be in (0, 1] m";
  if (!(bounds.rotation > 0.0 && bounds.rotation <= 3.14)) return "reference bound rotation must be in (0, 3.14] rad";
  return "";
}

void OperatorReference::anchor(const Pose& tip) {
  anchor_ = tip;
  reference_.pose = tip;
  reference_.twist.setZero();
  bounded_ = false;
}

const TipReference& OperatorReference::update(OffsetFrame frame, const Pose& offset, const Vec6& twist,
                                              const Pose& tip) {
  Pose wanted;
  if (frame == OffsetFrame::kAnchorTip) {
    wanted = anchor_ * offset;
  } else {
    wanted.p = anchor_.p + offset.p;
    wanted.R = offset.R * anchor_.R;
  }
  Pose held = wanted;
  bounded_ = false;
  const Vec3 dp = wanted.p - tip.p;
  if (const double distance = dp.norm(); distance > bounds_.position) {
    held.p = tip.p + dp * (bounds_.position / distance);
    bounded_ = true;
  }
  const Eigen::AngleAxisd dr(wanted.R * tip.R.transpose());
  if (dr.angle() > bounds_.rotation) {
    held.R = Eigen::AngleAxisd(bounds_.rotation, dr.axis()).toRotationMatrix() * tip.R;
    bounded_ = true;
  }
  if (bounded_) {
    // Move the anchor so that the same offset composes to the held reference: the excess is gone.
    if (frame == OffsetFrame::kAnchorTip) {
      anchor_ = held * offset.inverse();
    } else {
      anchor_.p = held.p - offset.p;
      anchor_.R = offset.R.transpose() * held.R;
    }
  }
  reference_.pose = held;
  if (bounded_) {
    reference_.twist.setZero();  // the arm cannot follow: no feed-forward pushing further
  } else if (frame == OffsetFrame::kAnchorTip) {
    reference_.twist << held.R * twist.head<3>(), held.R * twist.tail<3>();
  } else {
    reference_.twist = twist;
  }
  return reference_;
}

}  // namespace teleloco
