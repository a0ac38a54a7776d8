#pragma once
/// @file evdev_events.h
/// The event processing of the evdev drivers, apart from the device: a 3D mouse's or a
/// keyboard's event stream in, the held state out. Pure (no file descriptors, no clock), so it
/// is tested on the host from recorded sequences — SYN_DROPPED, silence, unplug — and the same
/// code runs behind libevdev on a real device. Events take effect at SYN_REPORT, the kernel's
/// frame; SYN_DROPPED throws the unfinished frame away, and the sync events libevdev then
/// delivers bring the state back (docs: libevdev's SYN_DROPPED handling).

#include <array>
#include <cstdint>

#include "hal/keyboard.h"
#include "hal/mouse.h"
#include "hal/time.h"

namespace teleloco::evdev {

// The kernel's codes (linux/input-event-codes.h), spelt out so that this header needs no
// kernel headers.
inline constexpr std::uint16_t kEvSyn = 0x00, kEvKey = 0x01, kEvRel = 0x02, kEvAbs = 0x03;
inline constexpr std::uint16_t kSynReport = 0, kSynDropped = 3;
inline constexpr std::uint16_t kBtn0 = 0x100, kBtn1 = 0x101;
inline constexpr std::uint16_t kKeyL = 38, kKeyM = 50, kKeySpace = 57, kKeyE = 18;

/// One event as the kernel delivers it, its time on CLOCK_MONOTONIC.
struct Event {
  hal::Nanoseconds time = 0;
  std::uint16_t type = 0;
  std::uint16_t code = 0;
  std::int32_t value = 0;
};

enum class AxisKind : std::uint8_t { kRelative, kAbsolute };

struct AxisRange {
  std::int32_t minimum = -350;
  std::int32_t maximum = 350;
};

struct MouseEventSettings {
  AxisKind kind = AxisKind::kRelative;       ///< REL_X..REL_RZ or ABS_X..ABS_RZ (codes 0–5)
  std::array<AxisRange, 6> ranges{};         ///< ABS only: the device's ranges (EVIOCGABS)
  double nominal_counts = 350.0;             ///< ABS half-ranges are scaled to this many counts
  /// Silence after which an axis reads 0 [ns]. REL: per axis (a held axis repeats its value
  /// with every report, a released one sends nothing: the kernel drops zero REL values). ABS:
  /// for the whole device (the kernel drops unchanged ABS values, so a steady axis is silent).
  hal::Nanoseconds silence_timeout = 100 * hal::kMillisecond;
  std::array<std::uint16_t, 2> buttons{kBtn0, kBtn1};
};

struct EventCounters {
  std::uint64_t reports = 0;     ///< SYN_REPORT frames applied
  std::uint64_t dropped = 0;     ///< SYN_DROPPED seen
  std::uint64_t discarded = 0;   ///< events of frames thrown away after SYN_DROPPED
  std::uint64_t ignored = 0;     ///< events this device does not use
};

class MouseEvents {
 public:
  explicit MouseEvents(const MouseEventSettings& settings = {}) : settings_(settings) {}
  void process(const Event& event);
  /// The held state at time now: axes [counts], zeroed where silent; buttons; the newest frame's
  /// time as the stamp.
  void sample(hal::Nanoseconds now, hal::MouseState& state) const;
  const EventCounters& counters() const { return counters_; }

 private:
  double toCounts(int axis, std::int32_t value) const;

  MouseEventSettings settings_;
  // The frame being read (until SYN_REPORT) and the state it is applied to.
  std::array<std::int32_t, 6> pending_axes_{};
  std::array<bool, 6> pending_axis_set_{};
  std::array<bool, 2> pending_buttons_{};
  std::array<bool, 2> pending_button_set_{};
  std::array<double, 6> axes_{};
  std::array<hal::Nanoseconds, 6> axis_time_{};
  std::array<bool, 2> buttons_{};
  hal::Nanoseconds last_frame_ = 0;
  bool any_frame_ = false;
  EventCounters counters_{};
};

struct KeyEventSettings {
  /// The key code for each hal::Key (locomotion, manipulation, motion mode, engage).
  std::array<std::uint16_t, hal::kKeyCount> codes{kKeyL, kKeyM, kKeySpace, kKeyE};
};

class KeyEvents {
 public:
  explicit KeyEvents(const KeyEventSettings& settings = {}) : settings_(settings) {}
  void process(const Event& event);
  void sample(hal::Nanoseconds now, hal::KeyState& state) const;
  const EventCounters& counters() const { return counters_; }

 private:
  KeyEventSettings settings_;
  std::uint8_t pending_held_ = 0;
  std::uint8_t pending_changed_ = 0;
  std::uint8_t held_ = 0;
  hal::Nanoseconds last_frame_ = 0;
  EventCounters counters_{};
};

}  // namespace teleloco::evdev
