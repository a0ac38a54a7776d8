#pragma once
/// @file device_bring_up.h
/// Start-up and shut-down of a HAL device, as both sides do it.

#include <stdexcept>
#include <string>

#include "hal/device.h"

namespace teleloco::exec {

/// Configures (unless already); throws std::runtime_error with the device's reason.
inline void configureOnly(hal::Device& device) {
  if (device.state() == hal::DeviceState::kUnconfigured && device.configure() != hal::Status::kOk) {
    const std::string why = device.error();
    throw std::runtime_error(why.empty() ? std::string(device.name()) + ": could not be configured" : why);
  }
}

/// Configures (unless already) and activates; throws std::runtime_error with the device's reason.
inline void bringUp(hal::Device& device) {
  const bool configured =
      device.state() == hal::DeviceState::kInactive || device.configure() == hal::Status::kOk;
  if (!configured || device.activate() != hal::Status::kOk) {
    const std::string why = device.error();
    throw std::runtime_error(why.empty() ? std::string(device.name()) + ": could not be configured and activated"
                                         : why);
  }
}

/// Deactivates an active device (its outputs go safe); a refusal sends it to its error state.
inline void bringDown(hal::Device* device) {
  if (device && device->state() == hal::DeviceState::kActive && device->deactivate() != hal::Status::kOk) {
    device->onError();
  }
}

}  // namespace teleloco::exec
