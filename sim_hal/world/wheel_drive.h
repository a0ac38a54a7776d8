#pragma once
/// @file wheel_drive.h
/// The mecanum base's wheel drive model: each wheel's speed follows its command through a
/// first-order lag, limited in acceleration and speed. Pure and allocation-free; the world
/// turns its wheel speeds into the base's twist.

#include "control/base/mecanum.h"
#include "sim_hal/world/world.h"

namespace teleloco::sim {

class WheelDrive {
 public:
  /// settings: validated by the caller (all positive); step [s] > 0.
  WheelDrive(const DriveSettings& settings, double step);

  /// The commanded wheel speeds [rad/s]; clamped to ±wheel_speed_max, non-finite → 0.
  void setCommand(const WheelSpeeds& command);
  /// Advances the wheel speeds by one step.
  void update();
  const WheelSpeeds& speeds() const { return speeds_; }
  const WheelSpeeds& command() const { return command_; }

 private:
  double speed_max_;
  double max_change_;  // wheel_accel_max · step [rad/s per step]
  double alpha_;       // 1 − exp(−step/τ): exact discrete lag, so 63 % is reached at t = τ
  WheelSpeeds command_ = WheelSpeeds::Zero();
  WheelSpeeds speeds_ = WheelSpeeds::Zero();
};

}  // namespace teleloco::sim
