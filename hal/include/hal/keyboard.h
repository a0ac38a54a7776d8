#pragma once
/// @file keyboard.h
/// The mode keys of the arm interface.

#include <cstdint>

#include "hal/device.h"
#include "hal/time.h"

namespace teleloco::hal {

enum Key : std::uint8_t {
  kKeyLocomotion = 0,   ///< selects locomotion mode
  kKeyManipulation = 1, ///< selects manipulation mode
  kKeyMotionMode = 2,   ///< toggles translation / rotation
  kKeyEngage = 3,       ///< re-engages after the link or the robot recovered
  kKeyCount = 4,
};

struct KeyState {
  std::uint8_t held = 0;  ///< bit k set: key k is held now
  Nanoseconds stamp = 0;
  std::uint32_t faults = kFaultNone;
  bool isHeld(Key key) const { return (held >> key) & 1u; }
};

class Keyboard : public Device {
 public:
  virtual Status read(KeyState& state) = 0;
};

}  // namespace teleloco::hal
