// The link's authentication, peer binding, sessions and replay window (docs/protocols.md §4.7)
// over loopback, as an attacker would try them: datagrams from a third socket (another port,
// another address), without the key or with another, with ids far ahead, replays of captured
// datagrams within the session and from an earlier one — and the two ends restarted, each bound
// again within 2·T1 of its first datagram. The attacker on the path is a relay that both ends
// take as their peer (it forwards, captures and replays from the right address and port). Every
// wait is bounded; the ends run at a simulated 1 kHz on a manual clock.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <memory>
#include <vector>

#include "hal/linux/link_key.h"
#include "hal/linux/udp_link.h"
#include "tests/hal/linux/udp_link_fixtures.h"

namespace teleloco::test {
namespace {

using Datagram = std::vector<std::uint8_t>;

/// T1 of the shipped configuration (firmware/teleop/link_supervisor.h).
constexpr Nanoseconds kT1 = 20 * hal::kMillisecond;

/// A socket on 127.0.0.1 (or another loopback address) that both ends name as their peer: it
/// forwards what one sends to the other, keeps a copy of each, and sends what it is told.
class PathAttacker {
 public:
  explicit PathAttacker(const char* address = "127.0.0.1") : fd_(net::openUdp(net::endpoint(address, 0))) {}
  std::uint16_t port() const { return net::localPort(fd_.get()); }

  /// Forwards every datagram waiting (after a short bounded wait for the first) to the end that
  /// did not send it; returns how many. station, robot: the two ends' ports.
  int forward(std::uint16_t station, std::uint16_t robot) {
    int n = 0;
    if (!net::waitReadable(fd_.get(), kPatience)) return 0;
    for (int i = 0; i < 64; ++i) {
      sockaddr_in from{};
      std::array<std::uint8_t, 2048> buffer{};
      const long size = net::receiveDatagram(fd_.get(), buffer, &from);
      if (size < 0) break;
      const Datagram d(buffer.begin(), buffer.begin() + size);
      const bool from_station = ntohs(from.sin_port) == station;
      (from_station ? commands : statuses).push_back(d);
      send(d, from_station ? robot : station);
      ++n;
    }
    return n;
  }
  void send(const Datagram& d, std::uint16_t to) const {
    ASSERT_EQ(net::sendDatagram(fd_.get(), d, net::endpoint("127.0.0.1", to)), 0);
  }

  std::vector<Datagram> commands;  ///< station → robot, as captured
  std::vector<Datagram> statuses;  ///< robot → station

 private:
  net::FileDescriptor fd_;
};

/// The two ends with the attacker between them, each taking it for the other.
struct EndsOnAPath {
  EndsOnAPath() {
    station = makeStation(0);
    robot = makeRobot(0);
  }
  std::unique_ptr<hal::UdpStationLink> makeStation(std::uint16_t port) {
    hal::UdpLinkSettings s = loopbackSettings("station link");
    s.local_port = port;
    s.peer_port = path.port();
    auto link = std::make_unique<hal::UdpStationLink>(s, clock);
    EXPECT_EQ(link->configure(), Status::kOk) << link->error();
    EXPECT_EQ(link->activate(), Status::kOk) << link->error();
    return link;
  }
  std::unique_ptr<hal::UdpRobotLink> makeRobot(std::uint16_t port) {
    hal::UdpLinkSettings s = loopbackSettings("robot link");
    s.local_port = port;
    s.peer_port = path.port();
    auto link = std::make_unique<hal::UdpRobotLink>(s, clock);
    EXPECT_EQ(link->configure(), Status::kOk) << link->error();
    EXPECT_EQ(link->activate(), Status::kOk) << link->error();
    return link;
  }

  /// One simulated millisecond: the station sends, the path forwards, the robot receives and
  /// answers, the path forwards, the station receives. What each end took.
  struct Tick {
    bool robot_took = false;
    bool station_took = false;
  };
  Tick tick(std::uint32_t epoch = 1) {
    Tick t;
    hal::LinkCommand c;
    hal::LinkStatus s;
    if (station) {
      EXPECT_EQ(station->send(command(epoch)), Status::kOk);
    }
    if (station && robot) path.forward(station->localPort(), robot->localPort());
    clock.advance(200 * kUs);
    if (robot) {
      t.robot_took = robot->receive(c) == Status::kOk;
      clock.advance(300 * kUs);
      EXPECT_EQ(robot->send(status(epoch)), Status::kOk);
    }
    if (station && robot) path.forward(station->localPort(), robot->localPort());
    clock.advance(200 * kUs);
    if (station) t.station_took = station->receive(s) == Status::kOk;
    clock.advance(300 * kUs);
    return t;
  }
  /// Ticks until both ends took a message in one tick, at most max; the ticks it took.
  int bindBoth(int max = 10) {
    for (int k = 1; k <= max; ++k) {
      const Tick t = tick();
      if (t.robot_took && t.station_took) return k;
    }
    return -1;
  }

  ManualClock clock;
  PathAttacker path;
  std::unique_ptr<hal::UdpStationLink> station;
  std::unique_ptr<hal::UdpRobotLink> robot;
};

/// What an end's counters say it dropped for one reason.
std::uint64_t dropped(const hal::UdpLinkCounters& c, DropReason reason) { return c.dropped[reason]; }

TEST(UdpLinkSecurity, TheTwoEndsBindEachOtherWithinOneRoundTripAndAHalf) {
  EndsOnAPath e;
  // The station's first command names no session (unbound at the robot), the robot's answer binds
  // it at the station, the station's second command binds it at the robot.
  EXPECT_EQ(e.bindBoth(), 2);
  EXPECT_EQ(e.station->boundSession(), e.robot->session());
  EXPECT_EQ(e.robot->boundSession(), e.station->session());
  EXPECT_NE(e.station->session(), e.robot->session());
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kUnbound), 1u);
  EXPECT_EQ(e.robot->counters().bindings, 1u);
  EXPECT_EQ(e.station->counters().bindings, 1u);
  for (int k = 0; k < 20; ++k) {
    const EndsOnAPath::Tick t = e.tick();
    EXPECT_TRUE(t.robot_took && t.station_took) << "tick " << k;
  }
}

TEST(UdpLinkSecurity, ADatagramFromAnotherPortOrAddressIsForeignAndChangesNothing) {
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  // A captured, genuine command — sent again from another port of the peer's address, and from
  // another loopback address: foreign, whatever it holds.
  const Datagram genuine = e.path.commands.back();
  RawPeer other_port;
  other_port.sendBytes(e.robot->localPort(), genuine);
  PathAttacker other_address("127.0.0.2");
  other_address.send(genuine, e.robot->localPort());
  // And forged ones built from the document: far-ahead id, engage set, in the station's session.
  LinkPeer forger(e.station->session());
  linkwire::Stamps stamps = forger.next(e.clock.now());
  stamps.id = std::uint64_t{1} << 40;
  stamps.receiver_session = e.robot->session();
  hal::LinkCommand forged = command(9);
  forged.flags = hal::kLinkFlagEngage;
  forged.base_twist = {0.3, 0.0, 0.2};
  other_port.send(e.robot->localPort(), linkwire::CommandMessage{stamps, forged});
  ASSERT_TRUE(e.robot->waitReadable(kPatience));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));

  hal::LinkCommand c;
  EXPECT_EQ(e.robot->receive(c), Status::kError);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kForeign), 3u);
  EXPECT_EQ(e.robot->boundSession(), e.station->session());
  // The genuine station goes on as before: nothing was locked out.
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(e.tick(7).robot_took) << "tick " << k;
}

TEST(UdpLinkSecurity, WithoutTheKeyFromTheRightAddressNothingIsAcceptedAndNothingLocksOut) {
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  const std::uint16_t robot_port = e.robot->localPort();
  std::array<std::uint8_t, linkwire::kMaxMessageSize> bytes{};
  hal::LinkCommand forged = command(9);
  forged.flags = hal::kLinkFlagEngage;
  forged.base_twist = {0.3, 0.0, 0.2};
  // In the station's session, far ahead, engage set: under another key ...
  linkwire::Key wrong = testLinkKey();
  wrong.bytes[0] ^= 1;
  LinkPeer wrong_key(e.station->session(), wrong);
  linkwire::Stamps stamps = wrong_key.next(e.clock.now());
  stamps.id = std::uint64_t{1} << 40;
  stamps.receiver_session = e.robot->session();
  e.path.send(Datagram(bytes.begin(), bytes.begin() + wrong_key.encode(linkwire::CommandMessage{stamps, forged}, bytes)),
              robot_port);
  // ... with the tag zeroed (no key at all) and the CRC made good ...
  Datagram no_key = e.path.commands.back();
  std::fill(no_key.end() - 20, no_key.end() - 4, std::uint8_t{0});
  wire::putU32(no_key, no_key.size() - 4, wire::crc32(wire::ConstBytes(no_key).first(no_key.size() - 4)));
  e.path.send(no_key, robot_port);
  // ... a genuine command with its id moved far ahead (the CRC made good) ...
  Datagram advanced = e.path.commands.back();
  wire::putU64(advanced, 22, std::uint64_t{1} << 40);
  wire::putU32(advanced, advanced.size() - 4, wire::crc32(wire::ConstBytes(advanced).first(advanced.size() - 4)));
  e.path.send(advanced, robot_port);
  // ... and the previous protocol's command (version 1, no tag).
  Datagram version1 = e.path.commands.back();
  version1[2] = 1;
  wire::putU32(version1, version1.size() - 4, wire::crc32(wire::ConstBytes(version1).first(version1.size() - 4)));
  e.path.send(version1, robot_port);
  ASSERT_TRUE(e.robot->waitReadable(kPatience));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));

  hal::LinkCommand c;
  EXPECT_EQ(e.robot->receive(c), Status::kError);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kBadTag), 3u);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kBadVersion), 1u);
  for (int k = 0; k < 5; ++k) {
    const EndsOnAPath::Tick t = e.tick(3);
    EXPECT_TRUE(t.robot_took) << "tick " << k << ": the genuine station was locked out";
  }
}

TEST(UdpLinkSecurity, AReplayIsStaleWithinTheSessionAndNeverTakenAgain) {
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  for (int k = 0; k < 10; ++k) e.tick(std::uint32_t(k));
  const std::uint64_t stale_before = dropped(e.robot->counters(), DropReason::kStale);
  // Every command captured so far, replayed verbatim from the right address, newest first too.
  for (auto it = e.path.commands.rbegin(); it != e.path.commands.rend(); ++it) e.path.send(*it, e.robot->localPort());
  ASSERT_TRUE(e.robot->waitReadable(kPatience));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  hal::LinkCommand c;
  EXPECT_EQ(e.robot->receive(c), Status::kError);
  const std::uint64_t replays = e.path.commands.size();
  // The first one, which named no session, is of the bound session now but meant for none: a bad
  // session; every other one is stale.
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kStale) - stale_before, replays - 1);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kBadSession), 1u);
  EXPECT_TRUE(e.tick().robot_took);
}

TEST(UdpLinkSecurity, ARestartedStationIsBoundWithinTwoT1AndItsEarlierSessionIsRefused) {
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  for (int k = 0; k < 20; ++k) e.tick();
  const std::vector<Datagram> earlier = e.path.commands;
  const std::uint64_t earlier_session = e.station->session();
  const std::uint16_t port = e.station->localPort();

  // The station dies; 5 ms later a new one starts on the same port, a new session.
  e.station.reset();
  for (int k = 0; k < 5; ++k) e.tick();
  e.station = e.makeStation(port);
  ASSERT_NE(e.station->session(), earlier_session);
  const Nanoseconds first = e.clock.now();
  Nanoseconds bound = -1;
  for (int k = 0; k < 100 && bound < 0; ++k) {
    if (e.tick().robot_took) bound = e.clock.now() - hal::kMillisecond + 200 * kUs;
  }
  ASSERT_GE(bound, 0) << "the robot never took the new station";
  std::printf("a restarted station: accepted %.1f ms after its first datagram (2·T1 = %.0f ms)\n",
              hal::toSeconds(bound - first) * 1e3, hal::toSeconds(2 * kT1) * 1e3);
  EXPECT_LE(bound - first, 2 * kT1);
  EXPECT_EQ(e.robot->boundSession(), e.station->session());

  // The earlier session's datagrams, every one replayed from the right address: refused.
  for (const Datagram& d : earlier) e.path.send(d, e.robot->localPort());
  ASSERT_TRUE(e.robot->waitReadable(kPatience));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  hal::LinkCommand c;
  EXPECT_EQ(e.robot->receive(c), Status::kError);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kBadSession), earlier.size());
  EXPECT_EQ(e.robot->boundSession(), e.station->session());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(e.tick().robot_took) << "tick " << k;
}

TEST(UdpLinkSecurity, ARestartedRobotIsBoundWithinTwoT1AndItsEarlierSessionIsRefused) {
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  for (int k = 0; k < 20; ++k) e.tick();
  const std::vector<Datagram> earlier = e.path.statuses;
  const std::uint16_t port = e.robot->localPort();

  e.robot.reset();
  for (int k = 0; k < 5; ++k) e.tick();
  e.robot = e.makeRobot(port);
  const Nanoseconds first = e.clock.now();
  Nanoseconds bound = -1;
  for (int k = 0; k < 100 && bound < 0; ++k) {
    if (e.tick().station_took) bound = e.clock.now() - 300 * kUs;
  }
  ASSERT_GE(bound, 0) << "the station never took the new robot";
  std::printf("a restarted robot: accepted %.1f ms after its first datagram (2·T1 = %.0f ms)\n",
              hal::toSeconds(bound - first) * 1e3, hal::toSeconds(2 * kT1) * 1e3);
  EXPECT_LE(bound - first, 2 * kT1);
  EXPECT_EQ(e.station->boundSession(), e.robot->session());

  for (const Datagram& d : earlier) e.path.send(d, e.station->localPort());
  ASSERT_TRUE(e.station->waitReadable(kPatience));
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  hal::LinkStatus s;
  EXPECT_EQ(e.station->receive(s), Status::kError);
  EXPECT_EQ(dropped(e.station->counters(), DropReason::kBadSession), earlier.size());
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(e.tick().station_took) << "tick " << k;
}

TEST(UdpLinkSecurity, AnOldFirstContactReplayedNeverBinds) {
  // A datagram that named no session (a peer's first, before it heard this end), captured and
  // replayed more than the handshake's window later: authentic, but it echoes nothing of this
  // end's, so it never binds and the genuine peer is not displaced.
  EndsOnAPath e;
  ASSERT_EQ(e.bindBoth(), 2);
  auto other = e.makeStation(0);  // another station, never bound, says its first word
  ASSERT_EQ(other->send(command(5)), Status::kOk);
  e.path.forward(other->localPort(), e.robot->localPort());
  const Datagram first_contact = e.path.commands.back();
  other.reset();
  for (int k = 0; k < 1100; ++k) ASSERT_TRUE(e.tick().robot_took) << "tick " << k;
  const std::uint64_t unbound = dropped(e.robot->counters(), DropReason::kUnbound);
  e.path.send(first_contact, e.robot->localPort());
  ASSERT_TRUE(e.robot->waitReadable(kPatience));
  hal::LinkCommand c;
  EXPECT_EQ(e.robot->receive(c), Status::kError);
  EXPECT_EQ(dropped(e.robot->counters(), DropReason::kUnbound), unbound + 1);
  EXPECT_EQ(e.robot->boundSession(), e.station->session());
  EXPECT_TRUE(e.tick().robot_took);
}

TEST(UdpLinkSecurity, TheKeyFileIsRefusedWhenOthersCanReadItOrItIsMalformed) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/teleloco-test-link.key";
  std::remove(path.c_str());
  hal::writeNewLinkKey(path);
  const linkwire::Key key = hal::readLinkKey(path);
  const linkwire::Key again = hal::readLinkKey(path);
  EXPECT_EQ(key.bytes, again.bytes);
  try {
    hal::writeNewLinkKey(path);
    ADD_FAILURE() << "an existing key was overwritten";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "never overwritten")) << e.what();
  }
  const auto refused = [&](const char* why) {
    try {
      (void)hal::readLinkKey(path);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::runtime_error& e) {
      EXPECT_TRUE(contains(e.what(), path)) << e.what();
      return std::string(e.what());
    }
    return std::string();
  };
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  EXPECT_TRUE(contains(refused("group-readable"), "mode 0640")) << "the mode, named";
  ASSERT_EQ(::chmod(path.c_str(), 0604), 0);
  EXPECT_TRUE(contains(refused("others-readable"), "mode 0604"));
  ASSERT_EQ(::chmod(path.c_str(), 0600), 0);
  const auto rewrite = [&](const std::string& text) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(text.c_str(), f);
    std::fclose(f);
    ASSERT_EQ(::chmod(path.c_str(), 0600), 0);
  };
  const std::string hex64(64, 'a');
  rewrite(hex64.substr(0, 62) + "\n");
  EXPECT_TRUE(contains(refused("31 bytes"), "exactly 32 bytes"));
  rewrite(hex64 + "ab\n");
  EXPECT_TRUE(contains(refused("33 bytes"), "exactly 32 bytes"));
  rewrite(hex64.substr(0, 63) + "g\n");
  EXPECT_TRUE(contains(refused("not hex"), "hexadecimal"));
  rewrite("");
  (void)refused("empty");
  rewrite(hex64 + "\n");
  EXPECT_NO_THROW((void)hal::readLinkKey(path));
  std::remove(path.c_str());
  EXPECT_TRUE(contains(refused("missing"), "No such file"));
}

}  // namespace
}  // namespace teleloco::test
