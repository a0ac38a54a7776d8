#pragma once
/// @file can_transport.h
/// The small CAN interface the CANopen logic sits on, so that the same master and the same
/// drive emulator run over the kernel's SocketCAN (hal/linux/socketcan) and over an in-memory
/// bus in host tests (sim_hal/devices/memory_can_bus). Both calls never block and never throw.

#include <array>
#include <cstdint>

namespace teleloco::can {

/// A CAN 2.0A data frame (11-bit identifier, up to 8 bytes).
struct Frame {
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
};

enum class SendResult : std::uint8_t {
  kOk,
  kQueueFull,  ///< the transmit queue is full (ENOBUFS): the frame is dropped, not queued
  kError,      ///< the bus is off, the interface is down, or the frame is not CAN 2.0A
};

/// What the controller's error frames (or the in-memory bus) report.
struct BusStatus {
  bool bus_off = false;
  bool error_passive = false;
  bool error_warning = false;
  std::uint64_t error_frames = 0;  ///< error frames received
  std::uint64_t rx_overflow = 0;   ///< overflows the controller reported (its receive or transmit buffer)
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual SendResult send(const Frame& frame) = 0;
  /// The next received data frame; false if none is pending. Error frames are consumed here
  /// and update status(); they are never returned.
  virtual bool receive(Frame& frame) = 0;
  virtual const BusStatus& status() const = 0;
};

}  // namespace teleloco::can
