#pragma once
/// @file mecanum_floor.h
/// How the floor moves the mecanum base, derived from the wheels' geometry alone — not from the
/// controller's mecanum map (control/base/mecanum.h), so that a sign error in either cannot
/// cancel out: test_world_drive holds the two against each other.
///
/// Each wheel touches the floor through the free roller at its bottom. The roller's axis lies in
/// the floor plane at 45° to the wheel's rolling direction (x of the base), and the roller turns
/// freely about it, so the floor constrains one component of the contact point's velocity only:
/// along the roller's axis a, the hub's velocity v + ω ẑ × p equals the wheel's rolling
/// velocity r·w x̂:  a · (v + ω ẑ × p) = r·w·(a · x̂). Four wheels give four such rows for the
/// three unknowns (v_x, v_y, ω_z); the base moves with their least-squares solution (exact when
/// the wheels' speeds roll without slip).

#include <array>

#include <Eigen/Core>

#include "control/base/mecanum.h"

namespace teleloco::sim {

/// A wheel as the floor sees it: hub position in the base frame and the direction of its bottom
/// roller's axis (angle about z from the base's x axis).
struct FloorWheel {
  double x;           ///< [m]
  double y;           ///< [m]
  double roller_yaw;  ///< [rad]
};

/// The wheels in the controller's order (front-left, front-right, rear-left, rear-right). The
/// bottom rollers' axes: front-left and rear-right point forward-right (−45°), front-right and
/// rear-left forward-left (+45°) — the layout whose base moves left when the left wheels turn
/// backward and the right wheels forward.
std::array<FloorWheel, 4> floorWheels(const MecanumGeometry& g);

class MecanumFloor {
 public:
  explicit MecanumFloor(const MecanumGeometry& geometry);

  /// The base twist (v_x, v_y [m/s], ω_z [rad/s], base frame) the wheel speeds [rad/s] give.
  /// Allocation-free.
  Vec3 bodyTwist(const WheelSpeeds& wheels) const { return from_wheels_ * wheels; }

 private:
  Eigen::Matrix<double, 3, 4> from_wheels_;  // least squares of the rolling rows, times r·(a·x̂)
};

}  // namespace teleloco::sim
