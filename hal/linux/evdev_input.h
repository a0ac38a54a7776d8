#pragma once
/// @file evdev_input.h
/// The evdev backends of hal::Mouse (a 3D mouse: six axes as EV_REL or EV_ABS, BTN_0, BTN_1)
/// and hal::Keyboard (the mode keys, codes from configuration). A reader thread per device
/// blocks in poll(), feeds the events through the pure processors of evdev_events.h, publishes
/// the held state through a lock-free newest-value channel, and on an unplug (ENODEV) reports
/// the fault and reopens the device when it comes back. The loop's read() only takes the
/// newest state: bounded, allocation-free, never blocking.

#include <atomic>
#include <exception>
#include <cstdint>
#include <string>
#include <thread>

#include "hal/clock.h"
#include "hal/keyboard.h"
#include "hal/linux/evdev_device.h"
#include "hal/linux/evdev_events.h"
#include "hal/linux/latest_value.h"
#include "hal/mouse.h"

namespace teleloco::hal {

struct EvdevInputSettings {
  evdev::Match match;
  bool grab = false;                              ///< EVIOCGRAB: no other reader sees the events
  Nanoseconds reopen_period = 500 * kMillisecond; ///< retry after an unplug
  Nanoseconds poll_period = 5 * kMillisecond;     ///< the reader publishes at least this often
};

/// The reader thread shared by the mouse and the keyboard.
class EvdevInputThread {
 public:
  std::uint64_t unplugs() const { return unplugs_.load(); }
  std::uint64_t reopens() const { return reopens_.load(); }
  const std::string& devicePath() const { return device_.path(); }

 protected:
  explicit EvdevInputThread(EvdevInputSettings settings) : settings_(std::move(settings)) {}
  virtual ~EvdevInputThread() = default;  // a derived class stops the thread in its destructor
  EvdevInputThread(const EvdevInputThread&) = delete;
  EvdevInputThread& operator=(const EvdevInputThread&) = delete;

  /// Opens the device and checks it; throws naming the device and what is wrong.
  void openDevice();
  void startThread();
  void stopThread();
  bool unplugged() const { return unplugged_.load(); }

  // Called on the reader thread (and checkCapabilities from openDevice on the caller's).
  virtual void checkCapabilities(evdev::Device& device) = 0;
  virtual void onEvent(const evdev::Event& event) = 0;
  virtual void publish(Nanoseconds now) = 0;
  virtual void onUnplug(Nanoseconds now) = 0;

  EvdevInputSettings settings_;

 private:
  void run();
  evdev::Device device_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> unplugged_{false};
  std::atomic<std::uint64_t> unplugs_{0};
  std::atomic<std::uint64_t> reopens_{0};
};

/// What the mouse and the keyboard backends share: the lifecycle around the reader thread, the
/// newest-state channel, and the safe state on an unplug. Events is the device's processor
/// (evdev::MouseEvents, evdev::KeyEvents); the backend adds its capability check and says what
/// "nothing held" is for its state.
template <class Interface, class State, class Events>
class EvdevBackend : public LifecycleDevice<Interface>, protected EvdevInputThread {
 public:
  Status configure() override {
    if (this->lifecycle_.state() != DeviceState::kUnconfigured) return this->fail("configure", "not unconfigured");
    this->clearError();
    try {
      openDevice();
    } catch (const std::exception& e) {
      return this->fail("open", "%s", e.what());
    }
    return this->lifecycle_.configure();
  }
  Status activate() override {
    if (this->lifecycle_.state() != DeviceState::kInactive) return this->fail("activate", "not configured");
    state_ = {};
    startThread();
    return this->lifecycle_.activate();
  }
  Status deactivate() override {
    if (!this->lifecycle_.active()) return this->fail("deactivate", "not active");
    stopThread();
    return this->lifecycle_.deactivate();
  }
  void onError() override {
    release(state_);
    this->lifecycle_.fault();
  }
  /// The newest state the reader published; after an unplug nothing is held and the state says
  /// kFaultLinkLost until the device is back.
  Status read(State& state) override {
    if (!this->lifecycle_.active()) {
      state.faults |= kFaultNotActive;
      return Status::kError;
    }
    (void)latest_.take(state_);
    state = state_;
    if (unplugged()) {
      release(state);
      state.faults |= kFaultLinkLost;
    }
    return Status::kOk;
  }

  using EvdevInputThread::devicePath;
  using EvdevInputThread::reopens;
  using EvdevInputThread::unplugs;

 protected:
  /// clock: the time line of the published stamps (nullptr: CLOCK_MONOTONIC, the kernel's).
  EvdevBackend(EvdevInputSettings settings, const Clock* clock)
      : EvdevInputThread(std::move(settings)), clock_(clock) {}
  ~EvdevBackend() override { stopThread(); }

  /// No deflection, no key held: the input's safe state.
  virtual void release(State& state) const = 0;

  // The events are judged on the program's time line, not the kernel's: a silence timeout is a
  // span of the program's time, and under a scaled clock (HIL) the device's reports come on the
  // program's grid, so a kernel-time timeout would zero the axes between reports.
  void onEvent(const evdev::Event& event) override {
    evdev::Event e = event;
    e.time = programTime(e.time);
    events_.process(e);
  }
  void publish(Nanoseconds now) override {
    State s;
    events_.sample(programTime(now), s);
    latest_.publish(s);
  }
  void onUnplug(Nanoseconds now) override {
    State s;
    s.stamp = programTime(now);
    s.faults = kFaultLinkLost;
    latest_.publish(s);
  }
  Nanoseconds programTime(Nanoseconds monotonic) const { return clock_ ? clock_->fromMonotonic(monotonic) : monotonic; }

  Events events_;  // the reader thread's (and checkCapabilities', before the thread starts)

 private:
  const Clock* clock_;
  LatestValue<State> latest_;
  State state_{};  // the loop's
};

struct EvdevMouseSettings {
  std::string name = "3D mouse";
  EvdevInputSettings input{evdev::Match{"", 0x256f, 0xc635}};  ///< SpaceMouse Compact
  Nanoseconds silence_timeout = 100 * kMillisecond;            ///< see MouseEventSettings
  double nominal_counts = 350.0;                               ///< ABS half-range in counts
};

class EvdevMouse final : public EvdevBackend<Mouse, MouseState, evdev::MouseEvents> {
 public:
  /// clock: the time line of its stamps (nullptr: CLOCK_MONOTONIC).
  explicit EvdevMouse(EvdevMouseSettings settings, const Clock* clock = nullptr);
  ~EvdevMouse() override { stopThread(); }
  const char* name() const override { return settings_mouse_.name.c_str(); }
  evdev::AxisKind axisKind() const { return kind_; }

 private:
  void checkCapabilities(evdev::Device& device) override;
  void release(MouseState& state) const override { state.axes = {}; }

  EvdevMouseSettings settings_mouse_;
  evdev::AxisKind kind_ = evdev::AxisKind::kRelative;
};

struct EvdevKeyboardSettings {
  std::string name = "mode keys";
  EvdevInputSettings input;    ///< a path, or the keyboard's ids
  evdev::KeyEventSettings keys;
};

class EvdevKeyboard final : public EvdevBackend<Keyboard, KeyState, evdev::KeyEvents> {
 public:
  explicit EvdevKeyboard(EvdevKeyboardSettings settings, const Clock* clock = nullptr);
  ~EvdevKeyboard() override { stopThread(); }
  const char* name() const override { return settings_keys_.name.c_str(); }

 private:
  void checkCapabilities(evdev::Device& device) override;
  void release(KeyState& state) const override { state.held = 0; }  // no key stays held through an unplug

  EvdevKeyboardSettings settings_keys_;
};

}  // namespace teleloco::hal
