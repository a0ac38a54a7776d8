#include "control/interfaces/leader_arm.h"

#include <algorithm>
#include <cmath>

#include "control/hqp/tasks.h"

namespace teleloco {

Vec6 poseError(const Pose& actual, const Pose& desired) {
  Vec6 e;
  e << actual.p - desired.p, orientationError(actual.R, desired.R);
  return e;
}

const VecN& LeaderArmController::update(const Data& data, ControlMode mode,
                                        const PivotReference& pivot, double dt) {
  const double target = mode == ControlMode::kLocomotion ? 1.0 : 0.0;
  const double step = settings_.ramp_time > 0.0 ? dt / settings_.ramp_time : 1.0;
  blend_ += std::clamp(target - blend_, -step, step);
  tau_ = data.g + (1.0 - blend_) * data.c;
  if (blend_ > 0.0) {
    const Vec6 dx = poseError(data.oMtip, pivot.pose);
    const Vec6 dx_dot = data.tip_twist - pivot.velocity;
    const Vec6 wrench = data.Lambda * pivot.acceleration + data.C_X * pivot.velocity -
                        settings_.stiffness.cwiseProduct(dx) - settings_.damping.cwiseProduct(dx_dot);
    const VecN tau_n = -(settings_.nullspace_stiffness.cwiseProduct(data.q - settings_.nullspace_posture) +
                         settings_.nullspace_damping.cwiseProduct(data.qd));
    tau_ += blend_ * (data.J.transpose() * wrench + data.N * tau_n);
  }
  return tau_;
}

Vec3 HandleVelocityPlanner::twist(const Vec3& d) const {
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    const double beyond = std::max(std::abs(d(i)) - dead_zone(i), 0.0);
    const double fraction = std::min(beyond / (full_scale(i) - dead_zone(i)), 1.0);
    v(i) = std::copysign(fraction * maximum(i), d(i));
  }
  return v;
}

void HandleToFollower::anchor(const Pose& handle) {
  offset_ = Pose{};
  last_handle_ = handle.p;
  anchor_rotation_ = alignment_ * handle.R;
}

const Pose& HandleToFollower::update(const Pose& handle) {
  offset_.p += scale_ * (alignment_ * (handle.p - last_handle_));
  last_handle_ = handle.p;
  offset_.R = alignment_ * handle.R * anchor_rotation_.transpose();  // A R_h (A R_h0)ᵀ
  return offset_;
}

Vec6 HandleToFollower::twist(const Vec6& handle_twist) const {
  Vec6 out;
  out << scale_ * (alignment_ * handle_twist.head<3>()), alignment_ * handle_twist.tail<3>();
  return out;
}

}  // namespace teleloco
