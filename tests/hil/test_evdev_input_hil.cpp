// The evdev drivers (hal::EvdevMouse, hal::EvdevKeyboard) read back what the emulated devices
// write through the kernel: uinput → evdev → libevdev → the reader thread → the loop's read().
// Runs in the qemu guest (label hil); its time is unreliable, so every wait is a bounded poll
// with a loose limit.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <thread>

#include "hal/linux/evdev_input.h"
#include "hal/linux/realtime_clock.h"
#include "sim_hal/devices/uinput_devices.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::test {
namespace {

using hal::Status;

bool uinputAvailable() { return std::system("test -c /dev/uinput") == 0; }

class EvdevInputHil : public ::testing::Test {
 protected:
  void SetUp() override {
    if (uinputAvailable()) return;
    if (std::getenv("HIL_GUEST") != nullptr) FAIL() << "in the HIL guest without /dev/uinput";
    GTEST_SKIP() << "needs /dev/uinput (ctest -L hil in the guest)";
  }
};

/// Polls `done` every 5 ms for at most 3 s of wall time.
bool eventually(const std::function<bool()>& done) {
  for (int i = 0; i < 600; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

hal::EvdevMouseSettings mouseSettings() {
  hal::EvdevMouseSettings s;  // found by the SpaceMouse's ids, as on the robot
  s.input.reopen_period = 50 * hal::kMillisecond;
  s.silence_timeout = 200 * hal::kMillisecond;
  return s;
}

TEST_F(EvdevInputHil, RelativeMouseAxesAndButtonsArriveAndSilenceZeroesThem) {
  sim::UinputMouse device;
  hal::EvdevMouse mouse(mouseSettings());
  ASSERT_EQ(mouse.configure(), Status::kOk) << mouse.error();
  EXPECT_EQ(mouse.axisKind(), evdev::AxisKind::kRelative);
  ASSERT_EQ(mouse.activate(), Status::kOk) << mouse.error();
  hal::MouseState state;
  EXPECT_TRUE(eventually([&] {
    device.report({120, -40, 0, 0, 0, 0}, true, false);
    device.report({0, 0, 0, 15, 0, -300}, false, true);
    (void)mouse.read(state);
    return state.axes[0] == 120 && state.axes[1] == -40 && state.axes[5] == -300;
  })) << "axes " << state.axes[0] << " " << state.axes[1] << " " << state.axes[5];
  EXPECT_EQ(state.faults, 0u);
  device.buttons(true, false);
  EXPECT_TRUE(eventually([&] {
    (void)mouse.read(state);
    return state.buttons[0] && !state.buttons[1];
  }));
  // Released: the device goes silent and the held values fall to zero after the timeout.
  EXPECT_TRUE(eventually([&] {
    (void)mouse.read(state);
    return state.axes[0] == 0.0 && state.axes[5] == 0.0;
  }));
  ASSERT_EQ(mouse.deactivate(), Status::kOk);
}

// Under a scaled clock (HIL, docs/hil.md) a silence timeout is a span of the program's time: at a
// tenth of real time, 100 ms of program time is a second of real time. Judged on the kernel's
// time instead, the axes fell to zero between the world's reports (every 16 ms of program time
// per axis) and the mouse interface ran at a third of its rate.
TEST_F(EvdevInputHil, SilenceIsJudgedOnTheProgramsClock) {
  sim::UinputMouse device;
  const hal::ScaledClock clock(0.1);
  hal::EvdevMouseSettings settings = mouseSettings();
  settings.silence_timeout = 100 * hal::kMillisecond;
  hal::EvdevMouse mouse(settings, &clock);
  ASSERT_EQ(mouse.configure(), Status::kOk) << mouse.error();
  ASSERT_EQ(mouse.activate(), Status::kOk) << mouse.error();
  hal::MouseState state;
  ASSERT_TRUE(eventually([&] {
    device.report({120, 0, 0, 0, 0, 0}, true, false);  // the translation group
    (void)mouse.read(state);
    return state.axes[0] == 120;
  }));
  const auto reported = std::chrono::steady_clock::now();
  // 400 ms of real time is 40 ms of the program's: still within the timeout.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  (void)mouse.read(state);
  const double held_for = std::chrono::duration<double>(std::chrono::steady_clock::now() - reported).count();
  if (held_for < 0.9) {  // a stalled guest may have slept past the timeout: then nothing to judge
    EXPECT_EQ(state.axes[0], 120) << "zeroed after " << held_for << " s of real time";
  }
  // And silent once the program's 100 ms have passed (a second of real time).
  EXPECT_TRUE(eventually([&] {
    (void)mouse.read(state);
    return state.axes[0] == 0.0;
  }));
  EXPECT_LE(state.stamp, clock.now()) << "stamps are on the program's time line";
}

TEST_F(EvdevInputHil, AbsoluteMouseAxesAreScaledFromTheirRange) {
  sim::UinputMouseSettings settings;
  settings.axes = sim::AxisKind::kAbsolute;
  settings.abs_range = 500;  // ±500 raw reads as ±350 counts
  sim::UinputMouse device(settings);
  hal::EvdevMouse mouse(mouseSettings());
  ASSERT_EQ(mouse.configure(), Status::kOk) << mouse.error();
  EXPECT_EQ(mouse.axisKind(), evdev::AxisKind::kAbsolute);
  ASSERT_EQ(mouse.activate(), Status::kOk) << mouse.error();
  hal::MouseState state;
  EXPECT_TRUE(eventually([&] {
    device.report({500, -250, 0, 0, 0, 0}, true, false);
    (void)mouse.read(state);
    return state.axes[0] == 350.0 && state.axes[1] == -175.0;
  })) << state.axes[0] << " " << state.axes[1];
}

TEST_F(EvdevInputHil, AnUnplugFaultsAndTheDeviceIsReopenedWhenItComesBack) {
  auto device = std::make_unique<sim::UinputMouse>();
  hal::EvdevMouse mouse(mouseSettings());
  ASSERT_EQ(mouse.configure(), Status::kOk) << mouse.error();
  ASSERT_EQ(mouse.activate(), Status::kOk) << mouse.error();
  hal::MouseState state;
  device->report({200, 0, 0, 0, 0, 0}, true, false);
  device.reset();  // unplugged
  EXPECT_TRUE(eventually([&] {
    (void)mouse.read(state);
    return (state.faults & hal::kFaultLinkLost) != 0;
  }));
  EXPECT_EQ(state.axes[0], 0.0) << "no deflection survives an unplug";
  EXPECT_GE(mouse.unplugs(), 1u);
  device = std::make_unique<sim::UinputMouse>();  // plugged in again (maybe as another eventN)
  EXPECT_TRUE(eventually([&] {
    device->report({0, 77, 0, 0, 0, 0}, true, false);
    (void)mouse.read(state);
    return state.faults == 0 && state.axes[1] == 77.0;
  }));
  EXPECT_GE(mouse.reopens(), 1u);
}

TEST_F(EvdevInputHil, AKeyboardIsNotAMouseAndSaysWhy) {
  sim::UinputKeyboard keys;
  hal::EvdevMouseSettings settings;
  settings.input.match = evdev::Match{keys.devnode(), 0, 0};
  hal::EvdevMouse mouse(settings);
  EXPECT_EQ(mouse.configure(), Status::kError);
  EXPECT_NE(std::string(mouse.error()).find("not a 3D mouse"), std::string::npos) << mouse.error();
}

TEST_F(EvdevInputHil, TheModeKeysArriveAndAnUnplugReleasesThem) {
  auto keys = std::make_unique<sim::UinputKeyboard>();
  hal::EvdevKeyboardSettings settings;
  settings.input.match = evdev::Match{keys->devnode(), 0, 0};
  settings.input.reopen_period = 50 * hal::kMillisecond;
  hal::EvdevKeyboard keyboard(settings);
  ASSERT_EQ(keyboard.configure(), Status::kOk) << keyboard.error();
  ASSERT_EQ(keyboard.activate(), Status::kOk) << keyboard.error();
  hal::KeyState state;
  keys->press(evdev::kKeyM, true);
  EXPECT_TRUE(eventually([&] {
    (void)keyboard.read(state);
    return state.isHeld(hal::kKeyManipulation);
  }));
  keys->press(evdev::kKeyM, false);
  EXPECT_TRUE(eventually([&] {
    (void)keyboard.read(state);
    return !state.isHeld(hal::kKeyManipulation);
  }));
  keys->press(evdev::kKeySpace, true);
  EXPECT_TRUE(eventually([&] {
    (void)keyboard.read(state);
    return state.isHeld(hal::kKeyMotionMode);
  }));
  keys.reset();
  EXPECT_TRUE(eventually([&] {
    (void)keyboard.read(state);
    return (state.faults & hal::kFaultLinkLost) != 0 && state.held == 0;
  }));
}

TEST_F(EvdevInputHil, ReadAllocatesNothingWhileTheDeviceStreams) {
  sim::UinputMouse device;
  hal::EvdevMouse mouse(mouseSettings());
  ASSERT_EQ(mouse.configure(), Status::kOk) << mouse.error();
  ASSERT_EQ(mouse.activate(), Status::kOk) << mouse.error();
  hal::MouseState state;
  std::size_t allocations = 0;
  for (int i = 0; i < 200; ++i) {
    device.report({i % 300, 0, 0, 0, 0, 1 + i % 100}, true, true);  // the writer, outside the guard
    AllocationGuard guard;  // counts this thread only: the loop's read()
    (void)mouse.read(state);
    allocations += guard.count();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace teleloco::test
