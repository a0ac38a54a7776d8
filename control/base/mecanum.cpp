#include "control/base/mecanum.h"

#include <algorithm>

namespace teleloco {
namespace {
/// Rows: wheels; columns: v_x, v_y, ω_z; times 1/r.
Eigen::Matrix<double, 4, 3> inverseMap(const MecanumGeometry& g) {
  const double k = g.half_length + g.half_width;
  Eigen::Matrix<double, 4, 3> m;
  m << 1, -1, -k,  //
      1, 1, k,     //
      1, 1, -k,    //
      1, -1, k;
  return m / g.wheel_radius;
}
}  // namespace

WheelSpeeds wheelSpeedsFromTwist(const MecanumGeometry& g, const Vec3& twist) {
  return inverseMap(g) * twist;
}

Vec3 twistFromWheelSpeeds(const MecanumGeometry& g, const WheelSpeeds& w) {
  const double r = g.wheel_radius;
  const double k = g.half_length + g.half_width;
  return Vec3(r / 4.0 * (w(0) + w(1) + w(2) + w(3)), r / 4.0 * (-w(0) + w(1) + w(2) - w(3)),
              r / (4.0 * k) * (-w(0) + w(1) - w(2) + w(3)));
}

const Vec3& BaseTwistLimiter::update(const Vec3& desired_in, double dt) {
  const Vec3 desired = desired_in.allFinite() ? desired_in : Vec3::Zero();
  const Vec3 target = desired.cwiseMax(-limits_.v_max).cwiseMin(limits_.v_max);
  Vec3 change = target - twist_;
  double scale = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double allowed = limits_.a_max(i) * dt;
    if (std::abs(change(i)) > allowed) scale = std::min(scale, allowed / std::abs(change(i)));
  }
  twist_ += scale * change;
  const double fastest = wheelSpeedsFromTwist(geometry_, twist_).cwiseAbs().maxCoeff();
  if (fastest > limits_.wheel_speed_max) twist_ *= limits_.wheel_speed_max / fastest;
  return twist_;
}

}  // namespace teleloco
