#pragma once
/// @file udp_can_rig.h
/// Two can::UdpCanTransport ends on 127.0.0.1 (ephemeral ports, each the other's peer) as a bus
/// for the base rig (base_rig.h): UdpBaseRig runs the CiA 402 driver against the emulated drives
/// over real UDP, in the same lockstep as on the in-memory bus.
///
/// The lockstep's contract is that what one side sent is there when the other side next reads.
/// Loopback delivers within microseconds, but not inside sendto(): so each end's receive(),
/// finding its socket empty while the peer has sent more datagrams than this end has read (or
/// the kernel dropped), waits for them — at most kMaxWaits × kWait, then counts the read as
/// late. A test asserts late() == 0, so a run is the same as on the in-memory bus, step by step.

#include <cstdint>

#include "hal/linux/socket.h"
#include "hal/linux/udp_can.h"
#include "tests/support/base_rig.h"

namespace teleloco::test {

/// One end of the pair: the real transport, with receive() waiting for what is in flight.
class LockstepUdpEnd final : public can::Transport {
 public:
  static constexpr int kMaxWaits = 100;
  static constexpr hal::Nanoseconds kWait = 10 * hal::kMillisecond;

  LockstepUdpEnd(can::UdpCanTransport& self, const can::UdpCanTransport& peer) : self_(self), peer_(peer) {}

  /// After cut(), the frame goes nowhere and the sender cannot tell (a cable pulled).
  can::SendResult send(const can::Frame& frame) override {
    return cut_ ? can::SendResult::kOk : self_.send(frame);
  }
  bool receive(can::Frame& frame) override {
    if (cut_) return false;
    for (int i = 0; i < kMaxWaits; ++i) {
      if (self_.receive(frame)) return true;
      if (!inFlight()) return false;
      ++waits_;
      (void)net::waitReadable(self_.fd(), kWait);
    }
    ++late_;
    return false;
  }
  const can::BusStatus& status() const override { return self_.status(); }

  /// This end goes silent: it sends nothing more and reads nothing more.
  void cut() { cut_ = true; }
  /// Reads that gave up waiting for a datagram in flight.
  std::uint64_t late() const { return late_; }
  /// Times a read found a datagram in flight and waited for it.
  std::uint64_t waits() const { return waits_; }

 private:
  bool inFlight() const { return self_.counters().datagrams + self_.status().rx_overflow < peer_.counters().sent; }

  can::UdpCanTransport& self_;
  const can::UdpCanTransport& peer_;
  bool cut_ = false;
  std::uint64_t late_ = 0;
  std::uint64_t waits_ = 0;
};

inline can::UdpCanSettings loopbackEnd() {
  can::UdpCanSettings s;
  s.local_address = "127.0.0.1";
  s.peer_address = "127.0.0.1";
  return s;  // both ports 0: an ephemeral one here, the peer's set once it is bound
}

/// The drives' end and the driver's end, each the other's peer.
struct UdpRigBus {
  UdpRigBus()
      : drives_socket(loopbackEnd()),
        base_socket(loopbackEnd()),
        drives_end(drives_socket, base_socket),
        base_end(base_socket, drives_socket) {
    drives_socket.setPeerPort(base_socket.localPort());
    base_socket.setPeerPort(drives_socket.localPort());
  }
  UdpRigBus(const UdpRigBus&) = delete;
  UdpRigBus& operator=(const UdpRigBus&) = delete;

  can::Transport& drivesEnd() { return drives_end; }
  can::Transport& baseEnd() { return base_end; }

  can::UdpCanTransport drives_socket;
  can::UdpCanTransport base_socket;
  LockstepUdpEnd drives_end;
  LockstepUdpEnd base_end;
};

using UdpBaseRig = BasicBaseRig<UdpRigBus>;

}  // namespace teleloco::test
