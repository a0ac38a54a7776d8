#pragma once
/// @file uinput_devices.h
/// The operator's input devices as the kernel sees them: a virtual 3D mouse (SpaceMouse
/// Compact) and a virtual keyboard created through uinput, so that the evdev drivers read them
/// exactly as they read the real ones (/dev/input/eventN). Only where /dev/uinput exists: the
/// HIL guest (docs/hil.md), or a machine with the uinput module and write access to it.
///
/// What a reader sees (observed in the HIL guest, Debian's kernel; the evdev driver relies on it):
/// - the kernel drops an EV_REL value of 0 and an EV_ABS value equal to the device's current
///   one (the dedup is per device, across all readers); a SYN_REPORT with nothing left before
///   it is dropped too, so a report that changes nothing produces no frame at all;
/// - each reader has a ring of 128 events for the mouse, 64 for the keyboard (one slot stays
///   free): 32 unread 3-axis reports (4 events each) overflow it. The reader then gets
///   SYN_DROPPED (libevdev: LIBEVDEV_READ_STATUS_SYNC); libevdev discards what the kernel still
///   holds and fetches the state (ABS values, keys) with EVIOCG*; REL motion is simply lost;
/// - writing never blocks and never fails for a slow reader; evdev has the events before the
///   write() returns; /dev/input/eventN exists when the uinput create call returns;
/// - destroying the device is an unplug: the reader's next read fails with ENODEV, and events
///   still queued in the kernel are lost;
/// - event time stamps are CLOCK_REALTIME unless the reader sets EVIOCSCLOCKID
///   (libevdev_set_clock_id).
///
/// Not for the loop: construction allocates and may throw; the write calls are plain syscalls.
/// Single-threaded per object (a reader in another thread is fine: that is the kernel's side).

#include <linux/input-event-codes.h>

#include <array>
#include <cstdint>
#include <string>

#include "hal/linux/evdev_events.h"
#include "hal/time.h"

struct libevdev_uinput;

namespace teleloco::sim {

using AxisKind = evdev::AxisKind;  ///< REL or ABS axes, as the driver reads them

struct UinputMouseSettings {
  std::string name = "3Dconnexion SpaceMouse Compact";
  std::uint16_t vendor = 0x256f;   ///< USB vendor id (3Dconnexion)
  std::uint16_t product = 0xc635;  ///< USB product id (SpaceMouse Compact)
  /// REL_X..REL_RZ (most units), or ABS_X..ABS_RZ with range ±abs_range (some units).
  AxisKind axes = AxisKind::kRelative;
  int abs_range = 350;  ///< [counts] for kAbsolute; fuzz, flat and resolution are 0
};

/// A virtual SpaceMouse: six axes (x, y, z, rx, ry, rz in counts), BTN_0 and BTN_1, on
/// BUS_USB with the settings' ids. EV_MSC/MSC_SCAN is enabled as well (hid-generic gives the
/// real device that capability), so that raw() can inject it; nothing else sends it.
class UinputMouse {
 public:
  /// Creates the device (libevdev_uinput_create_from_device, LIBEVDEV_UINPUT_OPEN_MANAGED) and
  /// waits (≤ 2 s) for its /dev/input/eventN. Throws std::runtime_error naming the device and
  /// the reason (e.g. no /dev/uinput, no write access, no sysfs, no node).
  explicit UinputMouse(UinputMouseSettings s = {});
  /// Destroys the device: an unplug for every reader (ENODEV).
  ~UinputMouse();
  UinputMouse(const UinputMouse&) = delete;
  UinputMouse& operator=(const UinputMouse&) = delete;

  /// /dev/input/eventN; it exists when the constructor returns.
  const char* devnode() const { return devnode_.c_str(); }
  const UinputMouseSettings& settings() const { return settings_; }

  /// One report as the device sends it: the translation group (axes 0..2) and/or the rotation
  /// group (axes 3..5), then SYN_REPORT. axes [counts]. REL: a 0 is not written (the kernel
  /// would drop it anyway). ABS: values are clamped to ±abs_range; the kernel drops unchanged
  /// ones.
  void report(const std::array<int, 6>& axes, bool translation_group, bool rotation_group);
  /// EV_KEY BTN_0 and BTN_1 (1 = pressed), then SYN_REPORT. The kernel drops an unchanged state.
  void buttons(bool b0, bool b1);
  /// Any event, nothing added (tests: send EV_SYN/SYN_REPORT yourself). The kernel drops
  /// types and codes the device does not have.
  void raw(std::uint16_t type, std::uint16_t code, std::int32_t value);

  /// Writes that failed (libevdev_uinput_write_event < 0) since construction; 0 in practice.
  std::uint32_t writeFailures() const { return write_failures_; }

 private:
  void write(std::uint16_t type, std::uint16_t code, std::int32_t value);

  UinputMouseSettings settings_;
  libevdev_uinput* uidev_ = nullptr;
  std::string devnode_;
  std::uint32_t write_failures_ = 0;
};

struct UinputKeyboardSettings {
  std::string name = "teleloco test keyboard";
  std::array<std::uint16_t, hal::kKeyCount> keys{KEY_L, KEY_M, KEY_SPACE, KEY_E};  ///< the EV_KEY codes it has
};

/// A virtual keyboard with the settings' keys only (BUS_VIRTUAL, no EV_REP: the kernel's
/// autorepeat is off, so a held key sends nothing after its press).
class UinputKeyboard {
 public:
  /// As UinputMouse's constructor.
  explicit UinputKeyboard(UinputKeyboardSettings s = {});
  ~UinputKeyboard();
  UinputKeyboard(const UinputKeyboard&) = delete;
  UinputKeyboard& operator=(const UinputKeyboard&) = delete;

  const char* devnode() const { return devnode_.c_str(); }
  const UinputKeyboardSettings& settings() const { return settings_; }

  /// EV_KEY code (1 = down, 0 = up), then SYN_REPORT.
  void press(std::uint16_t code, bool down);
  /// Any event (e.g. EV_KEY value 2, an autorepeat, which the kernel passes even without EV_REP).
  void raw(std::uint16_t type, std::uint16_t code, std::int32_t value);

  std::uint32_t writeFailures() const { return write_failures_; }

 private:
  void write(std::uint16_t type, std::uint16_t code, std::int32_t value);

  UinputKeyboardSettings settings_;
  libevdev_uinput* uidev_ = nullptr;
  std::string devnode_;
  std::uint32_t write_failures_ = 0;
};

/// Plays the synthetic operator's deflections into a UinputMouse as the real device does: one
/// report every 8 ms, alternating the translation and the rotation group (starting with
/// translation), each carrying the held deflection; a button change goes out at the next
/// tick(), on its own. Not real-time critical.
class SpaceMouseFeeder {
 public:
  static constexpr hal::Nanoseconds kPeriod = 8 * hal::kMillisecond;
  /// After a stall of the caller, at most this many overdue reports are caught up; the rest
  /// are skipped (counted) on the same 8 ms grid; the groups still alternate.
  static constexpr int kMaxCatchUp = 2;

  explicit SpaceMouseFeeder(UinputMouse& mouse) : mouse_(mouse) {}

  /// The operator's hand, held until the next set(): deflection per axis [counts] (rounded to
  /// the nearest integer) and buttons.
  void set(const std::array<double, 6>& axes_counts, const std::array<bool, 2>& buttons);
  /// Emits what is due at now [ns, any monotonic time line]; call at least every 8 ms. The
  /// first call emits at once.
  void tick(hal::Nanoseconds now);

  std::uint64_t reportsSent() const { return reports_; }
  std::uint64_t reportsSkipped() const { return skipped_; }

 private:
  UinputMouse& mouse_;
  std::array<int, 6> axes_{};
  std::array<bool, 2> buttons_{};
  std::array<bool, 2> sent_buttons_{};
  bool started_ = false;
  bool next_is_translation_ = true;
  hal::Nanoseconds next_due_ = 0;
  std::uint64_t reports_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace teleloco::sim
