#pragma once
/// @file types.h
/// Fixed-size types shared by every algorithm of the model. The joint count is a compile-time
/// constant: everything a tick touches has a size known to the compiler and lives on the stack
/// or in a preallocated Data.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace teleloco {

/// Number of moving joints of the arm (Franka Panda class).
inline constexpr int kDof = 7;

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecN = Eigen::Matrix<double, kDof, 1>;
using MatN = Eigen::Matrix<double, kDof, kDof>;
/// Geometric Jacobian: rows 0–2 linear velocity, rows 3–5 angular velocity.
using Jacobian = Eigen::Matrix<double, 6, kDof>;
/// Transposed-shape matrices (n × 6), e.g. a generalised inverse of a Jacobian.
using MatN6 = Eigen::Matrix<double, kDof, 6>;

/// Skew-symmetric cross-product matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// A rigid transform (element of SE(3)): x_parent = R * x_child + p.
struct Pose {
  Mat3 R = Mat3::Identity();  ///< orientation of the child frame in the parent frame
  Vec3 p = Vec3::Zero();      ///< origin of the child frame in the parent frame [m]

  Pose operator*(const Pose& child) const { return {R * child.R, R * child.p + p}; }
  /// Maps a point given in the child frame into the parent frame.
  Vec3 act(const Vec3& x) const { return R * x + p; }
  Pose inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  /// Homogeneous 4×4 matrix.
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = R;
    T.topRightCorner<3, 1>() = p;
    return T;
  }
};

}  // namespace teleloco
