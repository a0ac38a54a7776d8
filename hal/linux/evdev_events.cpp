#include "hal/linux/evdev_events.h"

namespace teleloco::evdev {

double MouseEvents::toCounts(int axis, std::int32_t value) const {
  if (settings_.kind == AxisKind::kRelative) return value;
  const AxisRange& r = settings_.ranges[std::size_t(axis)];
  const double centre = 0.5 * (double(r.minimum) + double(r.maximum));
  const double half = 0.5 * (double(r.maximum) - double(r.minimum));
  return half > 0.0 ? (value - centre) * settings_.nominal_counts / half : 0.0;
}

void MouseEvents::process(const Event& e) {
  if (e.type == kEvSyn && e.code == kSynDropped) {
    // The frame in progress is incomplete: drop it; the sync events that follow restore state.
    for (std::size_t i = 0; i < 6; ++i) counters_.discarded += pending_axis_set_[i];
    pending_axis_set_ = {};
    pending_button_set_ = {};
    ++counters_.dropped;
    return;
  }
  if (e.type == kEvSyn && e.code == kSynReport) {
    for (std::size_t i = 0; i < 6; ++i) {
      if (!pending_axis_set_[i]) continue;
      axes_[i] = toCounts(int(i), pending_axes_[i]);
      axis_time_[i] = e.time;
    }
    for (std::size_t b = 0; b < 2; ++b) {
      if (pending_button_set_[b]) buttons_[b] = pending_buttons_[b];
    }
    pending_axis_set_ = {};
    pending_button_set_ = {};
    last_frame_ = e.time;
    any_frame_ = true;
    ++counters_.reports;
    return;
  }
  const std::uint16_t axis_type = settings_.kind == AxisKind::kRelative ? kEvRel : kEvAbs;
  if (e.type == axis_type && e.code < 6) {
    pending_axes_[e.code] = e.value;
    pending_axis_set_[e.code] = true;
    return;
  }
  if (e.type == kEvKey) {
    for (std::size_t b = 0; b < 2; ++b) {
      if (e.code == settings_.buttons[b]) {
        pending_buttons_[b] = e.value != 0;
        pending_button_set_[b] = true;
        return;
      }
    }
  }
  ++counters_.ignored;
}

void MouseEvents::sample(hal::Nanoseconds now, hal::MouseState& state) const {
  const bool device_silent = !any_frame_ || now - last_frame_ > settings_.silence_timeout;
  for (std::size_t i = 0; i < 6; ++i) {
    const bool silent = settings_.kind == AxisKind::kRelative ? now - axis_time_[i] > settings_.silence_timeout
                                                               : device_silent;
    state.axes[i] = silent ? 0.0 : axes_[i];
  }
  state.buttons = buttons_;
  state.stamp = last_frame_;
}

void KeyEvents::process(const Event& e) {
  if (e.type == kEvSyn && e.code == kSynDropped) {
    pending_changed_ = 0;
    ++counters_.dropped;
    return;
  }
  if (e.type == kEvSyn && e.code == kSynReport) {
    held_ = static_cast<std::uint8_t>((held_ & ~pending_changed_) | (pending_held_ & pending_changed_));
    pending_changed_ = 0;
    last_frame_ = e.time;
    ++counters_.reports;
    return;
  }
  if (e.type == kEvKey) {
    for (std::size_t k = 0; k < settings_.codes.size(); ++k) {
      if (e.code != settings_.codes[k]) continue;
      const auto bit = static_cast<std::uint8_t>(1u << k);
      pending_changed_ |= bit;
      // 1 press, 2 autorepeat (still held), 0 release
      pending_held_ = static_cast<std::uint8_t>(e.value != 0 ? (pending_held_ | bit) : (pending_held_ & ~bit));
      return;
    }
  }
  ++counters_.ignored;
}

void KeyEvents::sample(hal::Nanoseconds, hal::KeyState& state) const {
  state.held = held_;
  state.stamp = last_frame_;
}

}  // namespace teleloco::evdev
