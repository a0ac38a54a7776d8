#pragma once
/// @file can_transport.h
/// The small CAN interface the CANopen logic sits on, so that the same master and the same
/// drive emulator run over the kernel's SocketCAN (hal/linux/socketcan), over UDP between two
/// hosts (hal/linux/udp_can, docs/protocols.md §2.6) and over an in-memory bus in host tests
/// (sim_hal/devices/memory_can_bus). Both calls never block and never throw. Below it, what the
/// kernel-backed transports share: SocketCAN's identifier flags, the frames send() accepts, the
/// mapping of a failed write, the bound on what one receive() may skip.

#include <array>
#include <cerrno>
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

/// SocketCAN's identifier flag bits (linux/can.h `can_id`), also those of the UDP wire (§2.6).
inline constexpr std::uint32_t kExtendedFlag = 0x80000000u;  ///< EFF: a 29-bit identifier
inline constexpr std::uint32_t kRemoteFlag = 0x40000000u;    ///< RTR: a remote frame
inline constexpr std::uint32_t kErrorFlag = 0x20000000u;     ///< ERR: an error frame
inline constexpr std::uint32_t kStandardIdMask = 0x7FFu;          ///< 11 bits (CAN 2.0A)
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;     ///< 29 bits (CAN 2.0B)

/// What Transport::send() carries: a CAN 2.0A data frame (no flag bits, id ≤ 0x7FF, DLC ≤ 8).
inline bool isStandardDataFrame(const Frame& frame) { return frame.id <= kStandardIdMask && frame.dlc <= 8; }

/// send()'s answer to a write that failed with `error` (an errno): a full transmit queue
/// (ENOBUFS, EAGAIN = EWOULDBLOCK) drops the frame with kQueueFull; anything else is kError.
inline SendResult sendResultOf(int error) {
  return error == ENOBUFS || error == EAGAIN ? SendResult::kQueueFull : SendResult::kError;
}

/// Frames (or datagrams) one receive() consumes without returning one, at most: error frames,
/// frames it skips, malformed datagrams. Bounds the call against a flood of them.
inline constexpr int kMaxSkippedPerReceive = 16;

}  // namespace teleloco::can
