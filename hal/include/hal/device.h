#pragma once
/// @file device.h
/// The device lifecycle (ros2_control): configure (open, allocate) → activate → deactivate, and
/// onError. read/write are valid only while active. Every transition reports success as a value.

#include <array>
#include <cstdarg>
#include <cstdint>
#include <cstdio>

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
  /// After a fault whose cause may have cleared, at the operator's engage: the device's own
  /// recovery (a drive's fault reset and re-enable, an arm's reflex reset and torque control
  /// again), back to kActive. Slow and blocking, bounded by the device's timeouts: never called
  /// in the tick. kError, naming what refused, if the device would not come back.
  virtual Status recover() = 0;
  virtual DeviceState state() const = 0;
  /// Why the last transition failed, naming the device, the step and the cause ("" if none).
  virtual const char* error() const = 0;
};

/// A lifecycle state machine that backends embed, so that every device enforces the same order.
class Lifecycle {
 public:
  DeviceState state() const { return state_; }
  Status configure() { return move(DeviceState::kUnconfigured, DeviceState::kInactive); }
  Status activate() { return move(DeviceState::kInactive, DeviceState::kActive); }
  Status deactivate() { return move(DeviceState::kActive, DeviceState::kInactive); }
  void fault() { state_ = DeviceState::kFault; }
  /// A deliberate recovery (e.g. after a reflex was reset): kFault → kInactive.
  Status recover() { return move(DeviceState::kFault, DeviceState::kInactive); }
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
  /// A device without a recovery of its own comes back by a deactivate and an activate.
  Status recover() override {
    if (lifecycle_.active()) (void)this->deactivate();
    if (lifecycle_.state() == DeviceState::kFault) (void)lifecycle_.recover();
    return this->activate();
  }
  DeviceState state() const override { return lifecycle_.state(); }
  const char* error() const override { return error_.data(); }

 protected:
  /// Records "<name>: <step>: <cause>" as the error and returns kError; for transitions only.
  [[gnu::format(printf, 3, 4)]] Status fail(const char* step, const char* cause_format, ...) {
    int used = std::snprintf(error_.data(), error_.size(), "%s: %s: ", this->name(), step);
    if (used < 0) used = 0;
    if (static_cast<std::size_t>(used) < error_.size()) {
      std::va_list args;
      va_start(args, cause_format);
      std::vsnprintf(error_.data() + used, error_.size() - static_cast<std::size_t>(used), cause_format, args);
      va_end(args);
    }
    return Status::kError;
  }
  void clearError() { error_[0] = '\0'; }

  Lifecycle lifecycle_;

 private:
  std::array<char, 256> error_{};
};

}  // namespace teleloco::hal
