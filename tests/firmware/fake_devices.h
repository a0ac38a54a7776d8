#pragma once
// Fake HAL backends for the teleoperation system's tests: states the test sets, commands the
// test reads back, and switches to make a device go stale or fail.

#include <functional>

#include "hal/arm.h"
#include "hal/base.h"
#include "hal/clock.h"
#include "hal/keyboard.h"
#include "hal/mouse.h"

namespace teleloco::test {

template <class Interface>
class FakeDevice : public hal::LifecycleDevice<Interface> {
 public:
  const char* name() const override { return "fake"; }
  hal::Status activate() override {
    return fail_activate ? hal::Status::kError : hal::LifecycleDevice<Interface>::activate();
  }
  /// The device's own recovery: refused while refuse_recovery, else its fault (the test's) cleared.
  hal::Status recover() override {
    ++recoveries;
    if (refuse_recovery) return this->fail("recover", "refused (the test's)");
    clearFault();
    return hal::LifecycleDevice<Interface>::recover();
  }
  bool fail_activate = false;
  bool refuse_recovery = false;
  int recoveries = 0;

 protected:
  virtual void clearFault() {}
};

class FakeClock final : public hal::Clock {
 public:
  hal::Nanoseconds now() const override { return now_; }
  void sleepUntil(hal::Nanoseconds t) override { if (t > now_) now_ = t; }
  hal::Nanoseconds now_ = 0;
};

class FakeArm final : public FakeDevice<hal::Arm> {
 public:
  explicit FakeArm(const hal::Clock& clock) : clock_(clock) {}
  hal::Status configure() override {
    if (on_configure) on_configure();  // e.g. a slow arm: the test moves its clock
    return FakeDevice<hal::Arm>::configure();
  }
  std::function<void()> on_configure;
  hal::Status read(hal::ArmState& s) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    s = state;
    s.stamp = frozen ? frozen_stamp : clock_.now();
    if (!frozen && !repeat) ++sequence;
    s.sequence = sequence;
    return hal::Status::kOk;
  }
  hal::Status write(const hal::ArmCommand& c) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    command = c;
    ++writes;
    return hal::Status::kOk;
  }
  void clearFault() override { state.faults = 0; }
  hal::ArmState state{};
  hal::ArmCommand command{};
  bool frozen = false;  // the state stops updating (a stale driver)
  bool repeat = false;  // fresh stamps, but the same sequence number (a driver that repeats itself)
  hal::Nanoseconds frozen_stamp = 0;
  std::uint64_t sequence = 0;
  int writes = 0;

 private:
  const hal::Clock& clock_;
};

class FakeBase final : public FakeDevice<hal::Base> {
 public:
  explicit FakeBase(const hal::Clock& clock) : clock_(clock) {}
  hal::Status activate() override {
    activated_at = clock_.now();  // from here on, drives would watch the controller's heartbeat
    return FakeDevice<hal::Base>::activate();
  }
  hal::Status read(hal::BaseState& s) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    ++reads;
    s.wheel_velocity = command.wheel_velocity;  // an ideal drive
    s.stamp = clock_.now();
    s.faults = fault_bits;
    return hal::Status::kOk;
  }
  hal::Status write(const hal::BaseCommand& c) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    if (first_write_at < 0) first_write_at = clock_.now();
    command = c;
    ++writes;
    return hal::Status::kOk;
  }
  void clearFault() override { fault_bits = 0; }
  hal::Nanoseconds activated_at = -1;
  hal::Nanoseconds first_write_at = -1;  ///< the first heartbeat the loop sends, in a real base
  hal::BaseCommand command{};
  int reads = 0;
  int writes = 0;
  std::uint32_t fault_bits = 0;  // reported with every state

 private:
  const hal::Clock& clock_;
};

class FakeMouse final : public FakeDevice<hal::Mouse> {
 public:
  hal::Status read(hal::MouseState& s) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    s = state;
    return hal::Status::kOk;
  }
  hal::MouseState state{};
};

class FakeKeyboard final : public FakeDevice<hal::Keyboard> {
 public:
  hal::Status read(hal::KeyState& s) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    s = state;
    return hal::Status::kOk;
  }
  hal::KeyState state{};
};

}  // namespace teleloco::test
