#pragma once
/// @file socketcan.h
/// can::Transport over a raw SocketCAN socket (CAN_RAW) bound to one interface (can0, vcan0):
/// non-blocking, error frames enabled with CAN_RAW_ERR_FILTER (bus-off, controller state,
/// restarts) and folded into status(). A full transmit queue (ENOBUFS, EAGAIN) drops the frame
/// and says so; nothing ever waits.

#include <string>

#include "hal/linux/can_transport.h"
#include "hal/linux/socket.h"

namespace teleloco::can {

class SocketCanTransport final : public Transport {
 public:
  /// Opens and binds; throws std::runtime_error naming the interface, the step and the cause
  /// (e.g. no CAN in the kernel: "socket(AF_CAN): Address family not supported by protocol").
  explicit SocketCanTransport(const std::string& interface);

  SendResult send(const Frame& frame) override;
  bool receive(Frame& frame) override;
  const BusStatus& status() const override { return status_; }
  int fd() const { return fd_.get(); }

 private:
  void noteErrorFrame(std::uint32_t error_class, const std::uint8_t* data);

  net::FileDescriptor fd_;
  BusStatus status_{};
};

}  // namespace teleloco::can
