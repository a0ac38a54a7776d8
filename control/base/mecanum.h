#pragma once
/// @file mecanum.h
/// Kinematics of a four-wheel mecanum base (rollers at ±45°, Summit-XL-Steel class) and the
/// limits on its commanded twist. Wheel order: front-left, front-right, rear-left, rear-right;
/// base frame x forward, y left, z up.

#include <Eigen/Core>

#include "control/model/types.h"

namespace teleloco {

using WheelSpeeds = Eigen::Vector4d;  ///< [rad/s], positive drives the base forward

struct MecanumGeometry {
  double wheel_radius = 0.12;   ///< [m]
  double half_length = 0.2225;  ///< wheel centres at x = ±half_length [m]
  double half_width = 0.2045;   ///< wheel centres at y = ±half_width [m]
};

/// Inverse kinematics: wheel speeds for the base twist (v_x, v_y [m/s], ω_z [rad/s]).
WheelSpeeds wheelSpeedsFromTwist(const MecanumGeometry& g, const Vec3& twist);

/// Forward kinematics (odometry): the twist the wheel speeds produce (least squares; exact for
/// speeds that roll without slip).
Vec3 twistFromWheelSpeeds(const MecanumGeometry& g, const WheelSpeeds& wheels);

struct BaseLimits {
  Vec3 v_max = Vec3(1.0, 1.0, 1.0);   ///< |v_x|, |v_y| [m/s], |ω_z| [rad/s]
  Vec3 a_max = Vec3(1.0, 1.0, 1.5);   ///< per-axis acceleration [m/s², rad/s²]
  double wheel_speed_max = 20.0;      ///< [rad/s]
};

/// Limits a desired twist stream: magnitude per axis, then acceleration (the change is scaled
/// as a whole, so a ramp keeps its direction), then wheel-speed saturation (the whole twist is
/// scaled, so the base keeps its direction of motion). Allocation-free.
class BaseTwistLimiter {
 public:
  BaseTwistLimiter(const MecanumGeometry& geometry, const BaseLimits& limits)
      : geometry_(geometry), limits_(limits) {}

  /// The next commanded twist after dt [s]; non-finite input counts as a stop request.
  const Vec3& update(const Vec3& desired, double dt);
  const Vec3& twist() const { return twist_; }
  void reset() { twist_.setZero(); }

 private:
  MecanumGeometry geometry_;
  BaseLimits limits_;
  Vec3 twist_ = Vec3::Zero();
};

}  // namespace teleloco
