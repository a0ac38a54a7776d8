#include "hal/linux/evdev_input.h"

#include <poll.h>

#include <stdexcept>

#include "hal/linux/realtime_clock.h"
#include "hal/linux/thread_name.h"

namespace teleloco::hal {
namespace {

constexpr int kMaxEventsPerWake = 256;

int toPollMs(Nanoseconds t) { return static_cast<int>((t + kMillisecond - 1) / kMillisecond); }

}  // namespace

// ------------------------------------------------------------------------- the reader thread

void EvdevInputThread::openDevice() {
  device_.open(settings_.match, settings_.grab);
  try {
    checkCapabilities(device_);
  } catch (...) {
    device_.close();
    throw;
  }
}

void EvdevInputThread::startThread() {
  stop_ = false;
  thread_ = std::thread([this] {
    nameThisThread("tl-evdev");
    run();
  });
}

void EvdevInputThread::stopThread() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void EvdevInputThread::run() {
  Nanoseconds next_reopen = 0;
  while (!stop_.load(std::memory_order_relaxed)) {
    const Nanoseconds now = monotonicNow();
    if (!device_.isOpen()) {
      if (now >= next_reopen) {
        next_reopen = now + settings_.reopen_period;
        try {
          openDevice();
          unplugged_ = false;
          ++reopens_;
        } catch (const std::exception&) {
          // not back yet: try again after reopen_period
        }
      }
      if (!device_.isOpen()) {
        pollfd none{-1, 0, 0};
        (void)::poll(&none, 0, toPollMs(settings_.poll_period));
        continue;
      }
    }
    pollfd p{device_.fd(), POLLIN, 0};
    (void)::poll(&p, 1, toPollMs(settings_.poll_period));
    const evdev::DrainResult result =
        device_.drain([this](const evdev::Event& e) { onEvent(e); }, kMaxEventsPerWake);
    if (result != evdev::DrainResult::kIdle || (p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      device_.close();  // unplugged (or broken): report it, then look for it again
      unplugged_ = true;
      ++unplugs_;
      onUnplug(monotonicNow());
      next_reopen = monotonicNow() + settings_.reopen_period;
      continue;
    }
    publish(monotonicNow());
  }
  device_.close();
}

// ------------------------------------------------------------------------- the mouse

EvdevMouse::EvdevMouse(EvdevMouseSettings settings, const Clock* clock)
    : EvdevBackend(settings.input, clock), settings_mouse_(std::move(settings)) {
  if (settings_mouse_.silence_timeout < kMillisecond) {
    throw std::invalid_argument(settings_mouse_.name + ": silence_timeout must be at least 1 ms");
  }
  if (!(settings_mouse_.nominal_counts > 0.0)) {
    throw std::invalid_argument(settings_mouse_.name + ": nominal_counts must be positive");
  }
}

void EvdevMouse::checkCapabilities(evdev::Device& device) {
  libevdev* dev = device.handle();
  auto all = [dev](unsigned type) {
    for (unsigned code = 0; code < 6; ++code) {
      if (!libevdev_has_event_code(dev, type, code)) return false;
    }
    return true;
  };
  evdev::MouseEventSettings s;
  s.silence_timeout = settings_mouse_.silence_timeout;
  s.nominal_counts = settings_mouse_.nominal_counts;
  if (all(EV_REL)) {
    s.kind = evdev::AxisKind::kRelative;
  } else if (all(EV_ABS)) {
    s.kind = evdev::AxisKind::kAbsolute;
    for (unsigned code = 0; code < 6; ++code) {
      const input_absinfo* info = libevdev_get_abs_info(dev, code);
      if (info == nullptr || info->maximum <= info->minimum) {
        throw std::runtime_error(device.path() + ": axis " + std::to_string(code) + " has no usable range");
      }
      s.ranges[code] = evdev::AxisRange{info->minimum, info->maximum};
    }
  } else {
    throw std::runtime_error(device.path() + " (" + libevdev_get_name(dev) +
                             "): has neither REL_X…REL_RZ nor ABS_X…ABS_RZ: not a 3D mouse");
  }
  if (!libevdev_has_event_code(dev, EV_KEY, BTN_0) || !libevdev_has_event_code(dev, EV_KEY, BTN_1)) {
    throw std::runtime_error(device.path() + ": has no BTN_0 and BTN_1");
  }
  kind_ = s.kind;
  events_ = evdev::MouseEvents(s);  // a (re)opened device starts from its own state
}

// ------------------------------------------------------------------------- the keyboard

EvdevKeyboard::EvdevKeyboard(EvdevKeyboardSettings settings, const Clock* clock)
    : EvdevBackend(settings.input, clock), settings_keys_(std::move(settings)) {
  events_ = evdev::KeyEvents(settings_keys_.keys);
}

void EvdevKeyboard::checkCapabilities(evdev::Device& device) {
  for (std::uint16_t code : settings_keys_.keys.codes) {
    if (!libevdev_has_event_code(device.handle(), EV_KEY, code)) {
      const char* key = libevdev_event_code_get_name(EV_KEY, code);
      throw std::runtime_error(device.path() + " (" + libevdev_get_name(device.handle()) + "): has no key " +
                               std::to_string(code) + " (" + (key != nullptr ? key : "unknown") + ")");
    }
  }
  events_ = evdev::KeyEvents(settings_keys_.keys);
}

}  // namespace teleloco::hal
