#include "sim_hal/world/mecanum_floor.h"

#include <cmath>

#include <Eigen/Dense>

namespace teleloco::sim {

std::array<FloorWheel, 4> floorWheels(const MecanumGeometry& g) {
  const double l = g.half_length;
  const double w = g.half_width;
  const double q = M_PI / 4.0;
  return {{{l, w, -q}, {l, -w, q}, {-l, w, q}, {-l, -w, -q}}};
}

MecanumFloor::MecanumFloor(const MecanumGeometry& geometry) {
  // Row i: a · (v + ω ẑ × p) = a_x (v_x − ω y) + a_y (v_y + ω x); right-hand side r·w·a_x.
  Eigen::Matrix<double, 4, 3> rows;
  Eigen::Vector4d rolling;  // r·(a · x̂) per wheel
  const std::array<FloorWheel, 4> wheels = floorWheels(geometry);
  for (int i = 0; i < 4; ++i) {
    const FloorWheel& wh = wheels[static_cast<std::size_t>(i)];
    const double ax = std::cos(wh.roller_yaw);
    const double ay = std::sin(wh.roller_yaw);
    rows.row(i) << ax, ay, -ax * wh.y + ay * wh.x;
    rolling(i) = geometry.wheel_radius * ax;
  }
  // One wheel's column at a time: a solve for a matrix right-hand side goes through Eigen's
  // blocked triangular kernel, which fuses multiply-adds on arm64 (compiler_flags.cmake).
  const Eigen::LDLT<Eigen::Matrix3d> normal(rows.transpose() * rows);
  for (int i = 0; i < 4; ++i) from_wheels_.col(i) = normal.solve(rows.row(i).transpose()) * rolling(i);
}

}  // namespace teleloco::sim
