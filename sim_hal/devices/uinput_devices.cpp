#include "sim_hal/devices/uinput_devices.h"

#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <linux/input.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>
#include <utility>

namespace teleloco::sim {
namespace {

constexpr auto kDevnodeTimeout = std::chrono::seconds(2);
constexpr auto kDevnodePoll = std::chrono::milliseconds(1);

[[noreturn]] void fail(const std::string& device, const std::string& what, int err) {
  throw std::runtime_error("uinput device '" + device + "': " + what + ": " + std::strerror(err));
}

/// Owns the template between libevdev_new and the device's creation.
struct Template {
  libevdev* dev = libevdev_new();
  ~Template() { libevdev_free(dev); }
  Template() = default;
  Template(const Template&) = delete;
  Template& operator=(const Template&) = delete;
};

void enable(const std::string& device, libevdev* dev, unsigned type, unsigned code,
            const void* data = nullptr) {
  const int rc = libevdev_enable_event_code(dev, type, code, data);
  if (rc != 0) {
    fail(device, "cannot enable event " + std::to_string(type) + "/" + std::to_string(code),
         EINVAL);
  }
}

/// Creates the device from the template and waits until its /dev/input/eventN exists
/// (devtmpfs makes it; there may be no udev). Returns the device; devnode is filled in.
libevdev_uinput* create(const std::string& device, const libevdev* tmpl, std::string& devnode) {
  libevdev_uinput* uidev = nullptr;
  const int rc = libevdev_uinput_create_from_device(tmpl, LIBEVDEV_UINPUT_OPEN_MANAGED, &uidev);
  if (rc < 0) fail(device, "cannot create it through /dev/uinput", -rc);

  const auto deadline = std::chrono::steady_clock::now() + kDevnodeTimeout;
  for (;;) {
    // libevdev finds the node through sysfs (/sys/devices/virtual/input/inputN/eventN).
    const char* node = libevdev_uinput_get_devnode(uidev);
    struct stat st {};
    if (node != nullptr && ::stat(node, &st) == 0 && S_ISCHR(st.st_mode)) {
      devnode = node;
      return uidev;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      const int err = node == nullptr ? ENOENT : errno;
      libevdev_uinput_destroy(uidev);
      fail(device,
           node == nullptr ? std::string("no event node in sysfs within 2 s")
                           : "no " + std::string(node) + " within 2 s",
           err);
    }
    std::this_thread::sleep_for(kDevnodePoll);
  }
}

int clampToInt(double v) {
  if (!(v == v)) return 0;  // NaN: no deflection
  constexpr double kMax = std::numeric_limits<int>::max();
  constexpr double kMin = std::numeric_limits<int>::min();
  return static_cast<int>(std::lround(std::clamp(v, kMin, kMax)));
}

}  // namespace

// --- UinputMouse

UinputMouse::UinputMouse(UinputMouseSettings s) : settings_(std::move(s)) {
  const std::string& n = settings_.name;
  if (settings_.axes == AxisKind::kAbsolute && settings_.abs_range <= 0) {
    fail(n, "abs_range must be positive", EINVAL);
  }
  Template t;
  if (t.dev == nullptr) fail(n, "libevdev_new", ENOMEM);
  libevdev_set_name(t.dev, n.c_str());
  libevdev_set_id_bustype(t.dev, BUS_USB);
  libevdev_set_id_vendor(t.dev, settings_.vendor);
  libevdev_set_id_product(t.dev, settings_.product);
  libevdev_set_id_version(t.dev, 0x0111);
  if (settings_.axes == AxisKind::kRelative) {
    for (unsigned code = REL_X; code <= REL_RZ; ++code) enable(n, t.dev, EV_REL, code);
  } else {
    input_absinfo abs{};
    abs.minimum = -settings_.abs_range;
    abs.maximum = settings_.abs_range;
    for (unsigned code = ABS_X; code <= ABS_RZ; ++code) enable(n, t.dev, EV_ABS, code, &abs);
  }
  enable(n, t.dev, EV_KEY, BTN_0);
  enable(n, t.dev, EV_KEY, BTN_1);
  enable(n, t.dev, EV_MSC, MSC_SCAN);
  uidev_ = create(n, t.dev, devnode_);
}

UinputMouse::~UinputMouse() { libevdev_uinput_destroy(uidev_); }

void UinputMouse::write(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  if (libevdev_uinput_write_event(uidev_, type, code, value) < 0) ++write_failures_;
}

static_assert(REL_X == 0 && REL_RZ == 5 && ABS_X == 0 && ABS_RZ == 5);

void UinputMouse::report(const std::array<int, 6>& axes, bool translation_group,
                         bool rotation_group) {
  const bool rel = settings_.axes == AxisKind::kRelative;
  for (unsigned i = 0; i < 6; ++i) {
    if ((i < 3 && !translation_group) || (i >= 3 && !rotation_group)) continue;
    const auto code = static_cast<std::uint16_t>(i);  // axis i is REL_X + i and ABS_X + i
    if (rel) {
      if (axes[i] != 0) write(EV_REL, code, axes[i]);
    } else {
      write(EV_ABS, code, std::clamp(axes[i], -settings_.abs_range, settings_.abs_range));
    }
  }
  write(EV_SYN, SYN_REPORT, 0);
}

void UinputMouse::buttons(bool b0, bool b1) {
  write(EV_KEY, BTN_0, b0 ? 1 : 0);
  write(EV_KEY, BTN_1, b1 ? 1 : 0);
  write(EV_SYN, SYN_REPORT, 0);
}

void UinputMouse::raw(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  write(type, code, value);
}

// --- UinputKeyboard

UinputKeyboard::UinputKeyboard(UinputKeyboardSettings s) : settings_(std::move(s)) {
  const std::string& n = settings_.name;
  Template t;
  if (t.dev == nullptr) fail(n, "libevdev_new", ENOMEM);
  libevdev_set_name(t.dev, n.c_str());
  libevdev_set_id_bustype(t.dev, BUS_VIRTUAL);
  for (const std::uint16_t key : settings_.keys) enable(n, t.dev, EV_KEY, key);
  uidev_ = create(n, t.dev, devnode_);
}

UinputKeyboard::~UinputKeyboard() { libevdev_uinput_destroy(uidev_); }

void UinputKeyboard::write(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  if (libevdev_uinput_write_event(uidev_, type, code, value) < 0) ++write_failures_;
}

void UinputKeyboard::press(std::uint16_t code, bool down) {
  write(EV_KEY, code, down ? 1 : 0);
  write(EV_SYN, SYN_REPORT, 0);
}

void UinputKeyboard::raw(std::uint16_t type, std::uint16_t code, std::int32_t value) {
  write(type, code, value);
}

// --- SpaceMouseFeeder

void SpaceMouseFeeder::set(const std::array<double, 6>& axes_counts,
                           const std::array<bool, 2>& buttons) {
  for (std::size_t i = 0; i < 6; ++i) axes_[i] = clampToInt(axes_counts[i]);
  buttons_ = buttons;
}

void SpaceMouseFeeder::tick(hal::Nanoseconds now) {
  if (!started_) {
    started_ = true;
    next_due_ = now;
  }
  if (buttons_ != sent_buttons_) {
    mouse_.buttons(buttons_[0], buttons_[1]);
    sent_buttons_ = buttons_;
  }
  int sent = 0;
  while (now >= next_due_) {
    if (sent == kMaxCatchUp) {
      // Too far behind: skip the missed slots, keep the phase of the 8 ms grid.
      const hal::Nanoseconds missed = (now - next_due_) / kPeriod + 1;
      skipped_ += static_cast<std::uint64_t>(missed);
      next_due_ += missed * kPeriod;
      break;
    }
    mouse_.report(axes_, next_is_translation_, !next_is_translation_);
    next_is_translation_ = !next_is_translation_;
    next_due_ += kPeriod;
    ++reports_;
    ++sent;
  }
}

}  // namespace teleloco::sim
