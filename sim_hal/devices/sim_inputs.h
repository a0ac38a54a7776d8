#pragma once
/// @file sim_inputs.h
/// The operator's input devices in simulation: a 3D mouse and a keyboard whose state the
/// synthetic operator sets (its hand on the cap, its fingers on the keys) and the executive
/// reads through the HAL, exactly as it would read the evdev drivers.

#include "hal/keyboard.h"
#include "hal/mouse.h"

namespace teleloco::sim {

class SimMouse final : public hal::LifecycleDevice<hal::Mouse> {
 public:
  const char* name() const override { return "sim 3D mouse"; }

  /// The operator's hand: deflection per axis [counts] and buttons held, at time stamp.
  void set(const std::array<double, 6>& axes, const std::array<bool, 2>& buttons,
           hal::Nanoseconds stamp) {
    state_.axes = axes;
    state_.buttons = buttons;
    state_.stamp = stamp;
  }
  hal::Status read(hal::MouseState& state) override {
    if (!lifecycle_.active()) {
      state.faults |= hal::kFaultNotActive;
      return hal::Status::kError;
    }
    state = state_;
    return hal::Status::kOk;
  }

 private:
  hal::MouseState state_{};
};

class SimKeyboard final : public hal::LifecycleDevice<hal::Keyboard> {
 public:
  const char* name() const override { return "sim keyboard"; }

  void set(std::uint8_t held, hal::Nanoseconds stamp) {
    state_.held = held;
    state_.stamp = stamp;
  }
  hal::Status read(hal::KeyState& state) override {
    if (!lifecycle_.active()) {
      state.faults |= hal::kFaultNotActive;
      return hal::Status::kError;
    }
    state = state_;
    return hal::Status::kOk;
  }

 private:
  hal::KeyState state_{};
};

}  // namespace teleloco::sim
