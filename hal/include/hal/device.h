#pragma once
/// @file device.h
/// The device lifecycle (ros2_control): configure (open, allocate) → activate → deactivate, and
/// onError. read/write are valid only while active. Every transition reports success as a value.

#include <cstdint>

namespace teleloco::hal {

enum class DeviceState : std::uint8_t { kUnconfigured, kInactive, kActive, kFault };

enum class [[nodiscard]] Status : std::uint8_t { kOk, kError };

/// Fault bits a device reports with its state (a set bit is an active fault).
enum FaultBits : std::uint32_t {
  kFaultNone = 0,
  kFaultStale = 1u << 0,          ///< no fresh data within the device's timeout
  kFaultLinkLost = 1u << 1,       ///< the transport reports the peer gone
  kFaultDriveError = 1u << 2,     ///< a drive/joint reports an error
  kFaultLimitViolation = 1u << 3, ///< a measured value is outside its physical limits
  kFaultNotActive = 1u << 4,      ///< read/write called outside the active state
};

class Device {
 public:
  virtual ~Device() = default;
  /// A short name for messages (not used in the loop).
  virtual const char* name() const = 0;
  /// Open and allocate; may be slow. kInactive on success.
  virtual Status configure() = 0;
  /// Start exchanging data. kActive on success.
  virtual Status activate() = 0;
  /// Stop exchanging data and leave outputs safe. kInactive.
  virtual Status deactivate() = 0;
  /// Called once when the executive detects a fault involving this device: go to the device's
  /// own safe output (zero torque/velocity) and kFault.
  virtual void onError() = 0;
  virtual DeviceState state() const = 0;
};

/// A lifecycle state machine that backends embed, so that every device enforces the same order.
class Lifecycle {
 public:
  DeviceState state() const { return state_; }
  Status configure() { return move(DeviceState::kUnconfigured, DeviceState::kInactive); }
  Status activate() { return move(DeviceState::kInactive, DeviceState::kActive); }
  Status deactivate() { return move(DeviceState::kActive, DeviceState::kInactive); }
  void fault() { state_ = DeviceState::kFault; }
  bool active() const { return state_ == DeviceState::kActive; }

 private:
  Status move(DeviceState from, DeviceState to) {
    if (state_ != from) return Status::kError;
    state_ = to;
    return Status::kOk;
  }
  DeviceState state_ = DeviceState::kUnconfigured;
};

/// A backend's lifecycle, written once: Interface is the device kind (Arm, Base, Mouse, …); a
/// backend adds its data path and overrides a transition only to make its outputs safe.
template <class Interface>
class LifecycleDevice : public Interface {
 public:
  Status configure() override { return lifecycle_.configure(); }
  Status activate() override { return lifecycle_.activate(); }
  Status deactivate() override { return lifecycle_.deactivate(); }
  void onError() override { lifecycle_.fault(); }
  DeviceState state() const override { return lifecycle_.state(); }

 protected:
  Lifecycle lifecycle_;
};

}  // namespace teleloco::hal
