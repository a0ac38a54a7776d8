#pragma once
/// @file base.h
/// A four-wheel mecanum base: wheel velocity commands out, measured wheel velocities in.
/// Wheel order: front-left, front-right, rear-left, rear-right.

#include <array>
#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

inline constexpr int kWheels = 4;
using WheelArray = std::array<double, kWheels>;

struct BaseState {
  WheelArray wheel_velocity{};  ///< measured [rad/s]
  Nanoseconds stamp = 0;
  std::uint32_t faults = kFaultNone;
  std::uint16_t drive_error = 0;  ///< the error code a drive reported (CiA 301 EMCY), 0: none
};

struct BaseCommand {
  WheelArray wheel_velocity{};  ///< desired [rad/s]
};

class Base : public Device {
 public:
  virtual Status read(BaseState& state) = 0;
  virtual Status write(const BaseCommand& command) = 0;
};

}  // namespace teleloco::hal
