#pragma once
/// @file evdev_device.h
/// One input device through libevdev: opened by path or found by its USB vendor/product ids,
/// event times on CLOCK_MONOTONIC, non-blocking reads with SYN_DROPPED handled by libevdev's
/// resync (the sync events are delivered like the others), an unplug seen as ENODEV, an
/// optional exclusive grab. Opening allocates and may throw; drain() does neither.

#include <libevdev/libevdev.h>

#include <cerrno>
#include <cstdint>
#include <string>

#include "hal/linux/evdev_events.h"
#include "hal/linux/socket.h"

namespace teleloco::evdev {

struct Match {
  std::string path;           ///< /dev/input/eventN; empty: find by the ids below
  std::uint16_t vendor = 0;
  std::uint16_t product = 0;
  std::string describe() const;
};

enum class DrainResult : std::uint8_t { kIdle, kUnplugged, kError };

class Device {
 public:
  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device() { close(); }

  /// Throws std::runtime_error naming the match and the cause.
  void open(const Match& match, bool grab);
  void close();
  bool isOpen() const { return dev_ != nullptr; }
  libevdev* handle() const { return dev_; }
  int fd() const { return fd_.get(); }
  const std::string& path() const { return path_; }

  /// Hands every pending event (at most max_events) to sink(const Event&).
  template <class Sink>
  DrainResult drain(Sink&& sink, int max_events) {
    input_event raw{};
    unsigned flags = LIBEVDEV_READ_FLAG_NORMAL;
    for (int i = 0; i < max_events; ++i) {
      const int rc = libevdev_next_event(dev_, flags, &raw);
      if (rc == -EAGAIN) {
        if (flags == LIBEVDEV_READ_FLAG_SYNC) {  // the resync is over: back to normal reading
          flags = LIBEVDEV_READ_FLAG_NORMAL;
          continue;
        }
        return DrainResult::kIdle;
      }
      if (rc == -ENODEV) return DrainResult::kUnplugged;
      if (rc < 0) return DrainResult::kError;
      if (rc == LIBEVDEV_READ_STATUS_SYNC) flags = LIBEVDEV_READ_FLAG_SYNC;  // SYN_DROPPED, or a sync delta
      sink(Event{static_cast<hal::Nanoseconds>(raw.input_event_sec) * hal::kSecond +
                     static_cast<hal::Nanoseconds>(raw.input_event_usec) * 1000,
                 raw.type, raw.code, raw.value});
    }
    return DrainResult::kIdle;
  }

 private:
  net::FileDescriptor fd_;
  libevdev* dev_ = nullptr;
  std::string path_;
};

}  // namespace teleloco::evdev
