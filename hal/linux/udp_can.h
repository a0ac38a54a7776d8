#pragma once
/// @file udp_can.h
/// can::Transport over UDP (docs/protocols.md §2.6), for hosts whose kernel has no SocketCAN:
/// one CAN frame per datagram, point-to-point between this end's bound address and one peer —
/// the controller's end and the end of the emulator that hosts every drive. Non-blocking: a
/// full socket queue (EAGAIN, ENOBUFS) drops the frame and says so; nothing ever waits.
/// receive() drops (and counts by reason) malformed datagrams and datagrams from anyone but the
/// peer, skips extended and remote frames as the SocketCAN transport does, and consumes error
/// frames into status(), which otherwise always reads error-active: UDP has no bus errors.
/// send()/receive() never allocate and never throw.

#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <string>

#include "hal/linux/can_transport.h"
#include "hal/linux/socket.h"
#include "hal/linux/udp_can_wire.h"

namespace teleloco::can {

struct UdpCanSettings {
  std::string local_address = "127.0.0.1";  ///< where this end binds (IPv4 dotted quad)
  std::uint16_t local_port = 0;             ///< 0: an ephemeral one (localPort() tells which)
  std::string peer_address = "127.0.0.1";   ///< the other end's IPv4 address
  std::uint16_t peer_port = 0;              ///< the other end's port; 0: setPeerPort() later
};

/// What one end has seen since it was opened.
struct UdpCanCounters {
  std::uint64_t sent = 0;            ///< datagrams sent
  std::uint64_t queue_full = 0;      ///< EAGAIN, ENOBUFS: the frame dropped, never waited on
  std::uint64_t send_errors = 0;     ///< any other send failure, or a send before the peer's port is known
  std::uint64_t refused = 0;         ///< frames send() refused: not CAN 2.0A data frames
  std::uint64_t datagrams = 0;       ///< datagrams read, whatever became of them
  std::uint64_t received = 0;        ///< data frames receive() returned
  std::uint64_t foreign = 0;         ///< datagrams from an address or port other than the peer's
  std::uint64_t skipped = 0;         ///< well-formed extended or remote frames: not this interface's
  std::uint64_t receive_errors = 0;  ///< recvfrom errors other than EAGAIN
  udpcan::DropCounters dropped{};    ///< malformed datagrams, by reason (§2.6)
};

class UdpCanTransport final : public Transport {
 public:
  /// Binds the socket; throws std::runtime_error naming the address and the cause (an address
  /// that is not a dotted quad, a port in use).
  explicit UdpCanTransport(const UdpCanSettings& settings);

  /// A CAN 2.0A data frame in one datagram to the peer. kError for any other frame (counted as
  /// refused) and before the peer's port is known; kQueueFull when the socket's queue is full.
  SendResult send(const Frame& frame) override;
  /// The next valid data frame from the peer; false once the socket is empty, or after
  /// kMaxSkippedPerReceive datagrams that were not one.
  bool receive(Frame& frame) override;
  /// Always error-active; error_frames counts the error frames received, rx_overflow the
  /// datagrams the kernel dropped for this socket (full receive buffer, bad UDP checksum: its
  /// SO_MEMINFO drop count, read each time receive() finds the socket empty).
  const BusStatus& status() const override { return status_; }

  /// The peer's port, for set-ups that learn it after opening (tests, two ephemeral ends).
  void setPeerPort(std::uint16_t port);
  std::uint16_t localPort() const { return net::localPort(fd_.get()); }
  const sockaddr_in& peer() const { return peer_; }
  const UdpCanCounters& counters() const { return counters_; }
  int fd() const { return fd_.get(); }

 private:
  void readKernelDrops();
  bool fromPeer(const sockaddr_in& from) const;

  net::FileDescriptor fd_;
  sockaddr_in peer_{};
  std::array<std::uint8_t, udpcan::kDatagramSize + 1> receive_buffer_{};  // +1: a long one shows
  std::array<std::uint8_t, udpcan::kDatagramSize> send_buffer_{};
  BusStatus status_{};
  UdpCanCounters counters_{};
};

}  // namespace teleloco::can
