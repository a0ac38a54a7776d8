#pragma once
/// @file teleop_util.h
/// Conversions the two sides share between HAL arrays and the controllers' Eigen types, and the
/// packing of poses and modes into the link's payloads — one copy for both.

#include <algorithm>
#include <array>
#include <cmath>

#include "control/interfaces/mode_manager.h"
#include "control/model/types.h"
#include "hal/arm.h"
#include "hal/time.h"

namespace teleloco::exec {

inline VecN toVec(const hal::JointArray& a) { return Eigen::Map<const VecN>(a.data()); }

inline bool finite(const hal::JointArray& a) {
  return std::all_of(a.begin(), a.end(), [](double x) { return std::isfinite(x); });
}

template <std::size_t N, class Vector>
void copyTo(std::array<double, N>& out, const Vector& v) {
  for (std::size_t i = 0; i < N; ++i) out[i] = v(Eigen::Index(i));
}

template <std::size_t N>
Eigen::Matrix<double, int(N), 1> fromArray(const std::array<double, N>& a) {
  return Eigen::Map<const Eigen::Matrix<double, int(N), 1>>(a.data());
}

inline void packPose(const Pose& pose, std::array<double, 3>& position, std::array<double, 4>& wxyz) {
  const Eigen::Quaterniond quaternion(pose.R);
  copyTo(position, pose.p);
  wxyz = {quaternion.w(), quaternion.x(), quaternion.y(), quaternion.z()};
}

inline Pose unpackPose(const std::array<double, 3>& position, const std::array<double, 4>& wxyz) {
  const Eigen::Quaterniond quaternion(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  return {quaternion.normalized().toRotationMatrix(), fromArray(position)};
}

/// An arm's state must advance. A tick may read the same state again (the arm's cycle and the
/// loop's are not in phase over a network), but a sequence that goes back, or stands still for
/// longer than the stale timeout while the driver keeps stamping it fresh, is a fault.
class SequenceWatch {
 public:
  void start(std::uint64_t sequence, hal::Nanoseconds now) {
    last_ = sequence;
    advanced_ = now;
  }
  /// True if the state is acceptable at now.
  bool update(std::uint64_t sequence, hal::Nanoseconds now, hal::Nanoseconds timeout) {
    if (sequence < last_) return false;
    if (sequence > last_) {
      last_ = sequence;
      advanced_ = now;
    }
    return now - advanced_ <= timeout;
  }

 private:
  std::uint64_t last_ = 0;
  hal::Nanoseconds advanced_ = 0;
};

inline std::uint8_t toByte(ControlMode mode) { return mode == ControlMode::kManipulation ? 1 : 0; }
inline std::uint8_t toByte(MotionMode mode) { return mode == MotionMode::kRotation ? 1 : 0; }

}  // namespace teleloco::exec
