#pragma once
/// @file udp_link_fixtures.h
/// What the link's transport tests share (test_udp_link, test_udp_link_security): a manual clock,
/// loopback settings with the test key, sample payloads, a raw peer in a session of its own, and
/// the two ends bound to each other. Every wait is bounded.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <string>
#include <thread>

#include "hal/linux/udp_link.h"
#include "tests/support/link_peer.h"

namespace teleloco::test {

using hal::Nanoseconds;
using hal::Status;
using wire::DropReason;

inline constexpr Nanoseconds kPatience = 2 * hal::kSecond;  // bound of every wait for a datagram
inline constexpr Nanoseconds kUs = 1000;

inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A clock that moves only when the test moves it.
class ManualClock final : public hal::Clock {
 public:
  Nanoseconds now() const override { return now_; }
  void sleepUntil(Nanoseconds t) override { if (t > now_) now_ = t; }
  void advance(Nanoseconds dt) { now_ += dt; }
  Nanoseconds now_ = 0;
};

inline hal::UdpLinkSettings loopbackSettings(const char* name) {
  hal::UdpLinkSettings s;
  s.name = name;
  s.local_address = "127.0.0.1";
  s.peer_address = "127.0.0.1";
  s.key = testLinkKey();
  return s;
}

inline hal::LinkCommand command(std::uint32_t epoch) {
  hal::LinkCommand c;
  c.control_mode = 1;
  c.interface = hal::LinkInterface::kArm;
  c.epoch = epoch;
  c.offset_position = {0.001 * epoch, 0.0, -0.5};
  c.offset_quaternion = {0.0, 0.0, 0.0, 1.0};
  c.twist[5] = 0.25;
  c.base_twist = {0.1, 0.0, 0.0};
  return c;
}

inline hal::LinkStatus status(std::uint32_t epoch) {
  hal::LinkStatus s;
  s.tip_position = {0.5, 0.0, 0.002 * epoch};
  s.tip_quaternion = {0.0, 1.0, 0.0, 0.0};
  s.epoch = epoch;
  s.faults = 4;
  s.hqp_status = 1;
  s.robot_state = hal::LinkState::kHolding;
  return s;
}

/// A raw UDP socket on 127.0.0.1 that crafts datagrams for one end and reads what it sends, in a
/// session of its own (LinkPeer): what it sends names the session it last heard, so its first
/// datagram after hearing the end binds it there (docs/protocols.md §4.7).
class RawPeer {
 public:
  RawPeer() : fd_(net::openUdp(net::endpoint("127.0.0.1", 0))) {}
  std::uint16_t port() const { return net::localPort(fd_.get()); }

  void sendBytes(std::uint16_t to, wire::ConstBytes bytes) const {
    ASSERT_EQ(net::sendDatagram(fd_.get(), bytes, net::endpoint("127.0.0.1", to)), 0);
  }
  template <class Message>
  void send(std::uint16_t to, const Message& message) const {
    std::array<std::uint8_t, linkwire::kMaxMessageSize> buffer{};
    sendBytes(to, wire::ConstBytes(buffer).first(peer.encode(message, buffer)));
  }
  /// A Status with this id (its payload's epoch too), in this peer's session: echoing the newest
  /// Command heard, or stamped as given.
  void sendStatus(std::uint16_t to, std::uint64_t id) {
    hearPending();
    linkwire::Stamps stamps = peer.next(0);
    stamps.id = id;
    send(to, linkwire::StatusMessage{stamps, status(static_cast<std::uint32_t>(id))});
  }
  void sendStatus(std::uint16_t to, std::uint64_t id, linkwire::Stamps stamps) {
    hearPending();
    stamps.id = id;
    send(to, linkwire::StatusMessage{peer.inSession(stamps), status(static_cast<std::uint32_t>(id))});
  }
  /// The next Command sent to this peer, within kPatience.
  bool receiveCommand(linkwire::CommandMessage& out) {
    if (!net::waitReadable(fd_.get(), kPatience)) return false;
    std::array<std::uint8_t, linkwire::kMaxMessageSize + 1> buffer{};
    const long n = net::receiveDatagram(fd_.get(), buffer);
    return n > 0 && peer.hear(wire::ConstBytes(buffer).first(std::size_t(n)), out, 0) == DropReason::kNone;
  }
  /// Hears every Command already here (none waited for).
  void hearPending() {
    std::array<std::uint8_t, linkwire::kMaxMessageSize + 1> buffer{};
    for (int i = 0; i < 4096; ++i) {
      const long n = net::receiveDatagram(fd_.get(), buffer);
      if (n < 0) return;
      linkwire::CommandMessage ignored;
      (void)peer.hear(wire::ConstBytes(buffer).first(std::size_t(n)), ignored, 0);
    }
  }

  test::LinkPeer peer;

 private:
  net::FileDescriptor fd_;
};

/// A station end whose peer is a RawPeer.
struct StationAndRawRobot {
  explicit StationAndRawRobot(hal::UdpLinkSettings settings = loopbackSettings("station link"))
      : station(settings, clock) {
    EXPECT_EQ(station.configure(), Status::kOk) << station.error();
    station.setPeerPort(robot.port());
    EXPECT_EQ(station.activate(), Status::kOk) << station.error();
  }
  /// Waits until the first datagram sent to the station is there, and a little more so that a
  /// burst sent before has all arrived.
  void settle() const {
    ASSERT_TRUE(station.waitReadable(kPatience));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  /// The first half of the handshake: the station sends (its id 1), the robot hears it; the
  /// robot's next status binds it at the station.
  void bind() {
    ASSERT_EQ(station.send(command(0)), Status::kOk);
    linkwire::CommandMessage heard;
    ASSERT_TRUE(robot.receiveCommand(heard));
  }
  ManualClock clock;
  RawPeer robot;
  hal::UdpStationLink station;
};

/// Both ends on one manual clock, each the other's peer, bound to each other by the handshake
/// (docs/protocols.md §4.7) in the 2 ms before time 0: the station's first command is unbound at
/// the robot, the robot's answer binds the robot at the station, the station's second command
/// the station at the robot. It keeps the tests' own timing (an answer 0.5 ms after a command,
/// each way 0.2 ms), so each of its round trips is 0.4 ms as theirs.
struct LinkPair {
  static constexpr std::uint64_t kHandshakeCommands = 2;  ///< sent by the station
  static constexpr std::uint64_t kHandshakeStatuses = 1;  ///< sent by the robot

  LinkPair() : station(loopbackSettings("station link"), clock), robot(loopbackSettings("robot link"), clock) {
    EXPECT_EQ(station.configure(), Status::kOk) << station.error();
    EXPECT_EQ(robot.configure(), Status::kOk) << robot.error();
    station.setPeerPort(robot.localPort());
    robot.setPeerPort(station.localPort());
    EXPECT_EQ(station.activate(), Status::kOk) << station.error();
    EXPECT_EQ(robot.activate(), Status::kOk) << robot.error();
    handshake();
  }
  void handshake() {
    hal::LinkCommand c;
    hal::LinkStatus s;
    clock.now_ = -2 * hal::kMillisecond;
    EXPECT_EQ(station.send(command(0)), Status::kOk);
    clock.advance(200 * kUs);
    EXPECT_TRUE(robot.waitReadable(kPatience));
    EXPECT_EQ(robot.receive(c), Status::kError) << "the station's first command binds nothing";
    clock.advance(300 * kUs);
    EXPECT_EQ(robot.send(status(0)), Status::kOk);
    clock.advance(200 * kUs);
    EXPECT_TRUE(station.waitReadable(kPatience));
    EXPECT_EQ(station.receive(s), Status::kOk) << "the robot's answer binds it at the station";
    clock.now_ = -hal::kMillisecond;
    EXPECT_EQ(station.send(command(0)), Status::kOk);
    clock.advance(200 * kUs);
    EXPECT_TRUE(robot.waitReadable(kPatience));
    EXPECT_EQ(robot.receive(c), Status::kOk) << "the station's second command binds it at the robot";
    clock.now_ = 0;
    EXPECT_EQ(station.boundSession(), robot.session());
    EXPECT_EQ(robot.boundSession(), station.session());
  }
  ManualClock clock;
  hal::UdpStationLink station;
  hal::UdpRobotLink robot;
};

}  // namespace teleloco::test
