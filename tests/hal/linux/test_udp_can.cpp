// can::UdpCanTransport on loopback (docs/protocols.md §2.6): two ends exchanging frames, and a
// raw socket in the peer's place sending crafted datagrams — every drop reason, foreign senders,
// extended, remote and error frames, a flooded receive buffer. Every wait is bounded; loopback
// delivers within microseconds, so the bounds only matter when something is wrong.

#include "hal/linux/udp_can.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hal/linux/realtime_clock.h"
#include "hal/linux/socket.h"
#include "tests/support/emulation.h"

namespace teleloco::test {
namespace {

using can::SendResult;
using udpcan::DropReason;
using Buffer = std::vector<std::uint8_t>;

constexpr hal::Nanoseconds kPatience = 2 * hal::kSecond;  // bound of every wait

can::UdpCanSettings loopback(std::uint16_t peer_port = 0) {
  can::UdpCanSettings s;
  s.local_address = "127.0.0.1";
  s.peer_address = "127.0.0.1";
  s.peer_port = peer_port;
  return s;
}

can::Frame frame(std::uint32_t id, std::uint8_t dlc, std::initializer_list<std::uint8_t> data = {}) {
  can::Frame f;
  f.id = id;
  f.dlc = dlc;
  std::size_t i = 0;
  for (const std::uint8_t b : data) f.data[i++] = b;
  return f;
}

/// Receives until a frame comes or `datagrams` have been read without one, within kPatience.
bool receiveWithin(can::UdpCanTransport& t, can::Frame& out, std::uint64_t datagrams = ~0ull) {
  const hal::Nanoseconds deadline = hal::monotonicNow() + kPatience;
  while (hal::monotonicNow() < deadline) {  // bounded by the deadline
    if (t.receive(out)) return true;
    if (t.counters().datagrams >= datagrams) return false;
    (void)net::waitReadable(t.fd(), deadline - hal::monotonicNow());
  }
  return false;
}

/// A raw UDP socket on 127.0.0.1 in the peer's place.
struct RawPeer {
  RawPeer() : fd(net::openUdp(net::endpoint("127.0.0.1", 0))) {}
  std::uint16_t port() const { return net::localPort(fd.get()); }
  void send(const Buffer& bytes, const can::UdpCanTransport& to) const {
    ASSERT_EQ(net::sendDatagram(fd.get(), bytes, net::endpoint("127.0.0.1", to.localPort())), 0);
  }
  net::FileDescriptor fd;
};

/// A valid datagram, by hand (§2.6): standard id `id`, DLC 2, data AA BB.
Buffer datagram(std::uint32_t can_id = 0x181) {
  return {0x54, 0x43, 0x01, 0x00, static_cast<std::uint8_t>(can_id), static_cast<std::uint8_t>(can_id >> 8),
          static_cast<std::uint8_t>(can_id >> 16), static_cast<std::uint8_t>(can_id >> 24),
          0x02, 0x00, 0x00, 0x00, 0xAA, 0xBB, 0, 0, 0, 0, 0, 0};
}

Buffer with(Buffer b, std::size_t at, std::uint8_t value) {
  b[at] = value;
  return b;
}

struct Pair {
  Pair() : a(loopback()), b(loopback()) {
    a.setPeerPort(b.localPort());
    b.setPeerPort(a.localPort());
  }
  can::UdpCanTransport a;
  can::UdpCanTransport b;
};

TEST(UdpCanTransport, StandardFramesWithDlc0To8ArriveWholeAndInOrder) {
  Pair p;
  const std::vector<can::Frame> frames = {frame(0x000, 2, {0x81, 0x00}), frame(0x080, 0),
                                          frame(0x7FF, 8, {1, 2, 3, 4, 5, 6, 7, 8}),
                                          frame(0x602, 8, {0x40, 0x61, 0x60, 0, 0, 0, 0, 0})};
  for (const can::Frame& f : frames) ASSERT_EQ(p.a.send(f), SendResult::kOk);
  for (const can::Frame& f : frames) {
    can::Frame got;
    ASSERT_TRUE(receiveWithin(p.b, got)) << std::hex << f.id;
    EXPECT_EQ(got.id, f.id);
    EXPECT_EQ(got.dlc, f.dlc);
    EXPECT_EQ(got.data, f.data);
  }
  EXPECT_EQ(p.a.counters().sent, frames.size());
  EXPECT_EQ(p.b.counters().received, frames.size());
  EXPECT_EQ(p.b.counters().dropped.total() + p.b.counters().foreign + p.b.counters().skipped, 0u);
  // The other way, and nothing comes back to its sender (SocketCAN's default).
  ASSERT_EQ(p.b.send(frame(0x701, 1, {0x05})), SendResult::kOk);
  can::Frame got;
  ASSERT_TRUE(receiveWithin(p.a, got));
  EXPECT_EQ(got.id, 0x701u);
  EXPECT_FALSE(p.b.receive(got));
  EXPECT_FALSE(p.a.receive(got));
  EXPECT_EQ(p.a.counters().datagrams, 1u);
  EXPECT_EQ(p.b.counters().datagrams, frames.size());
  // A UDP link has no bus errors.
  EXPECT_FALSE(p.a.status().bus_off || p.a.status().error_passive || p.a.status().error_warning);
}

TEST(UdpCanTransport, SendRefusesWhatIsNotACan20aDataFrameAndNeedsThePeersPort) {
  Pair p;
  for (const can::Frame& f : {frame(can::kExtendedFlag | 0x123, 0), frame(can::kRemoteFlag | 0x701, 1),
                              frame(0x800, 0), frame(0x123, 9), frame(can::kErrorFlag | 0x40, 8)}) {
    EXPECT_EQ(p.a.send(f), SendResult::kError) << std::hex << f.id;
  }
  EXPECT_EQ(p.a.counters().refused, 5u);
  EXPECT_EQ(p.a.counters().sent, 0u);
  can::UdpCanTransport lonely(loopback());  // peer port 0: not known yet
  EXPECT_EQ(lonely.send(frame(0x080, 0)), SendResult::kError);
  EXPECT_EQ(lonely.counters().send_errors, 1u);
  lonely.setPeerPort(p.b.localPort());
  EXPECT_EQ(lonely.send(frame(0x080, 0)), SendResult::kOk);
}

TEST(UdpCanTransport, AFullQueueIsKQueueFullAsOnSocketCan) {
  EXPECT_EQ(can::sendResultOf(ENOBUFS), SendResult::kQueueFull);
  EXPECT_EQ(can::sendResultOf(EAGAIN), SendResult::kQueueFull);
  EXPECT_EQ(can::sendResultOf(ENETUNREACH), SendResult::kError);
  EXPECT_EQ(can::sendResultOf(EMSGSIZE), SendResult::kError);
}

TEST(UdpCanTransport, MalformedDatagramsAreDroppedAndCountedByReasonAndTheNextValidOneReturned) {
  RawPeer peer;
  can::UdpCanTransport t(loopback(peer.port()));
  Buffer shorter = datagram();
  shorter.resize(12);
  const std::vector<std::pair<Buffer, DropReason>> cases = {
      {shorter, DropReason::kShort},
      {Buffer(200, 0), DropReason::kLong},  // longer than the receive buffer: truncated, still long
      {with(datagram(), 1, 0x4C), DropReason::kBadMagic},
      {with(datagram(), 2, 2), DropReason::kBadVersion},
      {with(datagram(), 8, 9), DropReason::kBadDlc},
      {with(datagram(), 5, 0x08), DropReason::kBadId},
      {with(datagram(), 9, 1), DropReason::kReservedNotZero},
      {with(datagram(), 15, 1), DropReason::kReservedNotZero},  // data byte 3, past DLC 2
  };
  for (const auto& c : cases) peer.send(c.first, t);
  peer.send(datagram(0x185), t);
  can::Frame got;
  ASSERT_TRUE(receiveWithin(t, got));
  EXPECT_EQ(got.id, 0x185u);
  EXPECT_EQ(got.dlc, 2);
  EXPECT_EQ(got.data[0], 0xAA);
  EXPECT_EQ(got.data[1], 0xBB);
  for (const auto& c : cases) {
    const std::uint64_t expected = c.second == DropReason::kReservedNotZero ? 2u : 1u;
    EXPECT_EQ(t.counters().dropped[c.second], expected) << udpcan::toString(c.second);
  }
  EXPECT_EQ(t.counters().dropped.total(), cases.size());
  EXPECT_EQ(t.counters().datagrams, cases.size() + 1);
  EXPECT_EQ(t.counters().received, 1u);
}

TEST(UdpCanTransport, ExtendedAndRemoteFramesAreSkippedAndErrorFramesCountedWithoutABusState) {
  RawPeer peer;
  can::UdpCanTransport t(loopback(peer.port()));
  peer.send(with(datagram(0x123), 7, 0x80), t);                  // extended id 0x123
  peer.send(with(with(datagram(0x701), 7, 0x40), 12, 0), t);     // remote (no data bytes allowed)
  Buffer error = with(datagram(0x040), 7, 0x20);                 // an error frame: bus-off class
  peer.send(error, t);
  peer.send(datagram(0x281), t);
  can::Frame got;
  ASSERT_TRUE(receiveWithin(t, got));
  EXPECT_EQ(got.id, 0x281u);
  EXPECT_EQ(t.counters().skipped, 1u) << "the remote frame with data AA BB is malformed, not skipped";
  EXPECT_EQ(t.counters().dropped[DropReason::kReservedNotZero], 1u);
  EXPECT_EQ(t.status().error_frames, 1u);
  EXPECT_FALSE(t.status().bus_off) << "error-active always: a UDP link has no bus errors";
  EXPECT_FALSE(t.status().error_passive || t.status().error_warning);
  // A well-formed remote frame (DLC 2, no data) is skipped.
  Buffer remote = with(datagram(0x701), 7, 0x40);
  remote[12] = remote[13] = 0;
  peer.send(remote, t);
  peer.send(datagram(0x282), t);
  ASSERT_TRUE(receiveWithin(t, got));
  EXPECT_EQ(got.id, 0x282u);
  EXPECT_EQ(t.counters().skipped, 2u);
}

TEST(UdpCanTransport, DatagramsFromAnyoneButThePeerAreForeign) {
  RawPeer peer;
  RawPeer stranger;
  can::UdpCanTransport t(loopback(peer.port()));
  stranger.send(datagram(0x201), t);
  peer.send(datagram(0x202), t);
  can::Frame got;
  ASSERT_TRUE(receiveWithin(t, got));
  EXPECT_EQ(got.id, 0x202u);
  EXPECT_EQ(t.counters().foreign, 1u);
  EXPECT_EQ(t.counters().received, 1u);
}

TEST(UdpCanTransport, ReceiveIsBoundedAgainstAFloodOfMalformedDatagrams) {
  RawPeer peer;
  can::UdpCanTransport t(loopback(peer.port()));
  const int flood = 3 * can::kMaxSkippedPerReceive;
  for (int i = 0; i < flood; ++i) peer.send(with(datagram(), 2, 9), t);
  peer.send(datagram(0x183), t);
  ASSERT_TRUE(net::waitReadable(t.fd(), kPatience));
  can::Frame got;
  int calls = 0;
  bool received = false;
  while (!received && calls < 100) {  // bounded
    ++calls;
    received = t.receive(got);
    if (!received) (void)net::waitReadable(t.fd(), kPatience);
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.id, 0x183u);
  EXPECT_GE(calls, 4) << "at most 16 datagrams consumed per call";
  EXPECT_EQ(t.counters().dropped[DropReason::kBadVersion], std::uint64_t(flood));
}

TEST(UdpCanTransport, DatagramsTheKernelDroppedShowAsReceiveOverflow) {
  if (test::underQemuUser()) GTEST_SKIP() << "qemu-user does not pass SO_RXQ_OVFL's control message on";
  RawPeer peer;
  can::UdpCanTransport t(loopback(peer.port()));
  constexpr int kSent = 5000;  // far more than a default receive buffer holds
  for (int i = 0; i < kSent; ++i) peer.send(datagram(0x181), t);
  can::Frame got;
  std::uint64_t received = 0;
  for (int i = 0; i < kSent && t.receive(got); ++i) ++received;  // bounded
  EXPECT_GT(received, 0u);
  EXPECT_GT(t.status().rx_overflow, 0u) << "read when receive() found the socket empty";
  EXPECT_LE(received + t.status().rx_overflow, std::uint64_t(kSent));
  std::printf("receive buffer flooded: %llu of %d received, %llu dropped by the kernel\n",
              static_cast<unsigned long long>(received), kSent,
              static_cast<unsigned long long>(t.status().rx_overflow));
}

TEST(UdpCanTransport, ABadAddressOrAPortInUseThrowsNamingIt) {
  can::UdpCanSettings bad = loopback();
  bad.peer_address = "127.0.0";
  EXPECT_THROW(can::UdpCanTransport{bad}, std::runtime_error);
  RawPeer taken;
  can::UdpCanSettings clash = loopback();
  clash.local_port = taken.port();
  try {
    can::UdpCanTransport t(clash);
    FAIL() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(taken.port())), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace teleloco::test
