#pragma once
/// @file mouse.h
/// A 3D mouse (SpaceMouse class): six axes in raw counts and two buttons. The driver keeps the
/// last value per axis (the kernel drops repeated values) and zeroes an axis after a timeout;
/// read() returns that held state.

#include <array>
#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

struct MouseState {
  std::array<double, 6> axes{};     ///< x, y, z, rx, ry, rz [counts]
  std::array<bool, 2> buttons{};    ///< held now
  Nanoseconds stamp = 0;            ///< time of the newest event
  std::uint32_t faults = kFaultNone;
};

class Mouse : public Device {
 public:
  virtual Status read(MouseState& state) = 0;
};

}  // namespace teleloco::hal
