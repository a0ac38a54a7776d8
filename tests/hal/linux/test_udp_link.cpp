// The link's UDP transport (hal::UdpStationLink, hal::UdpRobotLink) over loopback: the two ends
// at a simulated 1 kHz on a manual clock (so every stamp, hold and round trip is exact), crafted
// datagrams from a raw socket for ordering, duplicates, malformed input and exact round trips,
// and the impairment relay in real time for the round trip under delay. Every wait is bounded;
// loopback delivers within microseconds, so the bounds only matter when something is wrong.

#include "hal/linux/udp_link.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "hal/linux/realtime_clock.h"
#include "sim_hal/network/udp_impairment_relay.h"
#include "tests/hal/linux/udp_link_fixtures.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::test {
namespace {

TEST(UdpLink, SettingsAreValidatedWithNameAndRange) {
  ManualClock clock;
  hal::UdpLinkSettings s = loopbackSettings("station link");
  s.max_drain = 0;
  try {
    hal::UdpStationLink link(s, clock);
    FAIL() << "accepted max_drain = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "max_drain")) << e.what();
    EXPECT_TRUE(contains(e.what(), "datagrams")) << e.what();
  }
  s = loopbackSettings("robot link");
  s.peer_address = "robot.local";
  EXPECT_THROW(hal::UdpRobotLink(s, clock), std::runtime_error);
}

TEST(UdpLink, LifecycleErrorsNameDeviceStepAndCause) {
  ManualClock clock;
  RawPeer holder;  // holds a port
  hal::UdpLinkSettings s = loopbackSettings("station link");
  s.local_port = holder.port();
  hal::UdpStationLink busy(s, clock);
  EXPECT_EQ(busy.configure(), Status::kError);
  EXPECT_TRUE(contains(busy.error(), "station link: open the UDP socket:")) << busy.error();
  EXPECT_TRUE(contains(busy.error(), "in use")) << busy.error();
  EXPECT_EQ(busy.state(), hal::DeviceState::kUnconfigured);

  hal::UdpRobotLink robot(loopbackSettings("robot link"), clock);
  hal::LinkStatus out;
  EXPECT_EQ(robot.send(out), Status::kError) << "not configured";
  ASSERT_EQ(robot.configure(), Status::kOk);
  EXPECT_NE(robot.localPort(), 0);
  EXPECT_EQ(robot.activate(), Status::kError);
  EXPECT_TRUE(contains(robot.error(), "robot link: activate: no peer port")) << robot.error();
  hal::LinkCommand in;
  EXPECT_EQ(robot.receive(in), Status::kError) << "not active";
  EXPECT_EQ(robot.send(out), Status::kError) << "not active";
}

TEST(UdpLink, TheEndsExchangeAtOneKilohertzWithExactStampsAndRoundTrip) {
  LinkPair p;
  // Each tick: the station sends at t, the robot receives at t + 0.2 ms and answers at
  // t + 0.5 ms, the station receives at t + 0.7 ms. Round trip on both sides: 0.7 − 0.3 (held)
  // = 0.4 ms, exactly.
  constexpr int kTicks = 300;
  int commands = 0, statuses = 0;
  for (int k = 0; k < kTicks; ++k) {
    p.clock.now_ = k * hal::kMillisecond;
    ASSERT_EQ(p.station.send(command(static_cast<std::uint32_t>(k))), Status::kOk);
    p.clock.advance(200 * kUs);
    ASSERT_TRUE(p.robot.waitReadable(kPatience));
    hal::LinkCommand c;
    if (p.robot.receive(c) == Status::kOk && c.epoch == std::uint32_t(k) &&
        c.offset_position == command(std::uint32_t(k)).offset_position) {
      ++commands;
    }
    p.clock.advance(300 * kUs);
    ASSERT_EQ(p.robot.send(status(static_cast<std::uint32_t>(k))), Status::kOk);
    p.clock.advance(200 * kUs);
    ASSERT_TRUE(p.station.waitReadable(kPatience));
    hal::LinkStatus s;
    if (p.station.receive(s) == Status::kOk && s.epoch == std::uint32_t(k) &&
        s.robot_state == hal::LinkState::kHolding) {
      ++statuses;
    }
    EXPECT_EQ(p.station.lastArrival(), p.clock.now());
  }
  EXPECT_EQ(commands, kTicks);
  EXPECT_EQ(statuses, kTicks);
  const hal::LinkQuality station = p.station.quality();
  const hal::LinkQuality robot = p.robot.quality();
  EXPECT_EQ(station.round_trip, hal::toSeconds(400 * kUs));
  EXPECT_EQ(robot.round_trip, hal::toSeconds(400 * kUs));
  EXPECT_EQ(station.success_rate, 1.0f);
  EXPECT_EQ(robot.success_rate, 1.0f);
  EXPECT_EQ(station.received, std::uint64_t(kTicks) + LinkPair::kHandshakeStatuses);
  EXPECT_EQ(robot.received, std::uint64_t(kTicks) + LinkPair::kHandshakeCommands - 1);
  EXPECT_EQ(station.dropped, 0u);
  EXPECT_EQ(robot.dropped, 1u) << "the handshake's first command";
  EXPECT_EQ(p.robot.counters().dropped[DropReason::kUnbound], 1u);
  EXPECT_EQ(p.station.counters().round_trip_samples, std::uint64_t(kTicks) + LinkPair::kHandshakeStatuses);
  EXPECT_EQ(p.robot.counters().round_trip_samples, std::uint64_t(kTicks) + 1) << "the handshake's second command";
  EXPECT_EQ(p.station.counters().sent, std::uint64_t(kTicks) + LinkPair::kHandshakeCommands);

  // Nothing new: no message, and the window counts the empty period.
  hal::LinkStatus s;
  EXPECT_EQ(p.station.receive(s), Status::kError);
  EXPECT_FLOAT_EQ(p.station.quality().success_rate, 0.99f);
}

TEST(UdpLink, SendStampsIdTimeAndTheEchoOfTheNewestReceived) {
  StationAndRawRobot r;
  r.clock.now_ = 5 * hal::kMillisecond;
  ASSERT_EQ(r.station.send(command(1)), Status::kOk);
  linkwire::CommandMessage sent;
  ASSERT_TRUE(r.robot.receiveCommand(sent));
  EXPECT_EQ(sent.stamps.id, 1u);
  EXPECT_EQ(sent.stamps.sent, 5 * hal::kMillisecond);
  EXPECT_EQ(sent.stamps.echo, 0u) << "nothing received yet";
  EXPECT_EQ(sent.stamps.hold, 0);
  EXPECT_EQ(sent.payload.epoch, 1u);

  r.robot.sendStatus(r.station.localPort(), 40, {0, 0, 0, 123'456'789, 1, 5 * hal::kMillisecond, 0});
  r.settle();
  r.clock.now_ = 7 * hal::kMillisecond;
  hal::LinkStatus in;
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  r.clock.now_ = 7 * hal::kMillisecond + 250 * kUs;
  ASSERT_EQ(r.station.send(command(2)), Status::kOk);
  ASSERT_TRUE(r.robot.receiveCommand(sent));
  EXPECT_EQ(sent.stamps.id, 2u);
  EXPECT_EQ(sent.stamps.sent, 7 * hal::kMillisecond + 250 * kUs);
  EXPECT_EQ(sent.stamps.echo, 40u);
  EXPECT_EQ(sent.stamps.echo_sent, 123'456'789) << "the robot's own send time, copied back";
  EXPECT_EQ(sent.stamps.hold, 250 * kUs);

  EXPECT_EQ(sent.stamps.sender_session, r.station.session());
  EXPECT_EQ(sent.stamps.receiver_session, r.robot.peer.session()) << "the robot's status bound it";

  // Ids keep counting across a re-activation, and the binding is kept, so the robot never takes
  // them for stale ones and nothing of the robot's from before is taken again.
  ASSERT_EQ(r.station.deactivate(), Status::kOk);
  ASSERT_EQ(r.station.activate(), Status::kOk);
  ASSERT_EQ(r.station.send(command(3)), Status::kOk);
  ASSERT_TRUE(r.robot.receiveCommand(sent));
  EXPECT_EQ(sent.stamps.id, 3u);
  EXPECT_EQ(sent.stamps.receiver_session, r.robot.peer.session());
  EXPECT_EQ(sent.stamps.echo, 40u) << "the bound session's newest, kept";
  r.robot.sendStatus(r.station.localPort(), 40);
  r.settle();
  EXPECT_EQ(r.station.receive(in), Status::kError) << "a status from before the activation, again";
  EXPECT_EQ(r.station.counters().dropped[DropReason::kStale], 1u);
}

TEST(UdpLink, RoundTripIsTheEchoMinusTheHoldSmoothedOverAHundredMilliseconds) {
  StationAndRawRobot r;
  const std::uint16_t port = r.station.localPort();
  hal::LinkStatus in;
  // Command 1 sent at 10 ms; its echo arrives at 15 ms, held 2 ms by the robot: 3 ms.
  r.clock.now_ = 10 * hal::kMillisecond;
  ASSERT_EQ(r.station.send(command(1)), Status::kOk);
  linkwire::CommandMessage heard;
  ASSERT_TRUE(r.robot.receiveCommand(heard));  // the robot learns the station's session
  r.robot.sendStatus(port, 1, {0, 0, 0, 999, 1, 10 * hal::kMillisecond, 2 * hal::kMillisecond});
  r.settle();
  r.clock.now_ = 15 * hal::kMillisecond;
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(r.station.quality().round_trip, hal::toSeconds(3 * hal::kMillisecond)) << "the first sample";

  // Command 2 at 16 ms, echoed at 25 ms after a 1 ms hold: a sample of 8 ms, 10 ms after the
  // first, through a first-order filter of 100 ms.
  r.clock.now_ = 16 * hal::kMillisecond;
  ASSERT_EQ(r.station.send(command(2)), Status::kOk);
  r.robot.sendStatus(port, 2, {0, 0, 0, 999, 2, 16 * hal::kMillisecond, hal::kMillisecond});
  r.settle();
  r.clock.now_ = 25 * hal::kMillisecond;
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  const double expected = 3e-3 + (1.0 - std::exp(-0.1)) * (8e-3 - 3e-3);
  EXPECT_NEAR(r.station.quality().round_trip, expected, 1e-15);
  EXPECT_EQ(r.station.counters().round_trip_samples, 2u);

  // An echo of nothing this end sent (id 9) or none at all (0) gives no sample.
  r.robot.sendStatus(port, 3, {0, 0, 0, 999, 9, 0, 0});
  r.settle();
  r.clock.now_ = 26 * hal::kMillisecond;
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  r.robot.sendStatus(port, 4, {0, 0, 0, 999, 0, 0, 0});
  r.settle();
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(r.station.counters().round_trip_samples, 2u);
  EXPECT_NEAR(r.station.quality().round_trip, expected, 1e-15);
}

TEST(UdpLink, TheNewestWinsOverReorderingAndDuplicates) {
  StationAndRawRobot r;
  r.bind();
  const std::uint16_t port = r.station.localPort();
  hal::LinkStatus in;
  // One burst: 5, then an older one, a duplicate, another older one.
  for (const std::uint64_t id : {5, 3, 5, 4}) r.robot.sendStatus(port, id);
  r.settle();
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(in.epoch, 5u);
  EXPECT_EQ(r.station.counters().dropped[DropReason::kStale], 3u);
  in.epoch = 0;
  EXPECT_EQ(r.station.receive(in), Status::kError) << "nothing newer than 5";
  EXPECT_EQ(in.epoch, 0u) << "the message was touched";

  // Late ones alone are stale too; in a burst of newer ones the newest is returned.
  r.robot.sendStatus(port, 4);
  r.settle();
  EXPECT_EQ(r.station.receive(in), Status::kError);
  for (const std::uint64_t id : {6, 8, 7}) r.robot.sendStatus(port, id);
  r.settle();
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(in.epoch, 8u);
  EXPECT_EQ(r.station.counters().dropped[DropReason::kStale], 5u);
  EXPECT_EQ(r.station.quality().received, 3u) << "5, 6 and 8";
  EXPECT_EQ(r.station.quality().dropped, 5u);

  // Across the wrap-around of the peer's counter, in steps of less than half its range.
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  for (const std::uint64_t id : {std::uint64_t{1} << 62, std::uint64_t{1} << 63, 3 * (std::uint64_t{1} << 62), max - 1}) {
    r.robot.sendStatus(port, id);
    r.settle();
    ASSERT_EQ(r.station.receive(in), Status::kOk) << id;
  }
  for (const std::uint64_t id : {max, std::uint64_t{1}, max - 2}) r.robot.sendStatus(port, id);
  r.settle();
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(in.epoch, 1u) << "1 follows " << max;
  EXPECT_EQ(r.station.counters().dropped[DropReason::kStale], 6u);
}

TEST(UdpLink, MalformedDatagramsAreCountedByReasonAndNeverReturned) {
  StationAndRawRobot r;
  r.bind();
  const std::uint16_t port = r.station.localPort();
  std::array<std::uint8_t, 2000> bytes{};
  const wire::Bytes b(bytes);
  // A status in the robot's session (authentic, so each check below is the one that fails).
  const auto valid = [&](std::uint64_t id, const hal::LinkStatus& payload) {
    linkwire::Stamps stamps = r.robot.peer.next(0);
    stamps.id = id;
    return r.robot.peer.encode(linkwire::StatusMessage{stamps, payload}, b);
  };
  const auto reseal = [&](std::size_t size) {  // the CRC only: the frame's checks come first
    wire::putU32(b, size - 4, wire::crc32(wire::ConstBytes(bytes).first(size - 4)));
  };
  std::size_t n = valid(1, status(1));
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(10));  // short: a whole header, no more
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n + 1));  // long
  r.robot.sendBytes(port, wire::ConstBytes(bytes));               // 2000 bytes: truncated, long
  bytes[0] = 0x00;
  reseal(n);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad magic
  n = valid(1, status(1));
  bytes[2] = 1;
  reseal(n);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad version: version 1 is gone
  n = r.robot.peer.encode(linkwire::CommandMessage{r.robot.peer.next(0), command(1)}, b);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // a Command: bad kind
  n = valid(1, status(1));
  bytes[4] = 0x8F;
  reseal(n);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad length
  n = valid(1, status(1));
  bytes[50] ^= 0x40;
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad checksum
  n = valid(1, status(1));
  bytes[66] ^= 0x40;
  reseal(n);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad tag: a byte changed, the CRC made good
  hal::LinkStatus bad = status(1);
  bad.tip_position[0] = std::numeric_limits<double>::quiet_NaN();
  n = valid(1, bad);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // non-finite
  bad = status(1);
  bad.robot_state = static_cast<hal::LinkState>(9);
  n = valid(1, bad);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad value: link state
  bad = status(1);
  bad.tip_quaternion = {0.5, 1.0, 0.0, 0.0};
  n = valid(1, bad);
  r.robot.sendBytes(port, wire::ConstBytes(bytes).first(n));  // bad value: quaternion
  r.settle();

  hal::LinkStatus in;
  in.epoch = 1234;
  EXPECT_EQ(r.station.receive(in), Status::kError);
  EXPECT_EQ(in.epoch, 1234u) << "the message was touched";
  const wire::DropCounters& d = r.station.counters().dropped;
  EXPECT_EQ(d[DropReason::kShort], 1u);
  EXPECT_EQ(d[DropReason::kLong], 2u);
  EXPECT_EQ(d[DropReason::kBadMagic], 1u);
  EXPECT_EQ(d[DropReason::kBadVersion], 1u);
  EXPECT_EQ(d[DropReason::kBadKind], 1u);
  EXPECT_EQ(d[DropReason::kBadLength], 1u);
  EXPECT_EQ(d[DropReason::kBadChecksum], 1u);
  EXPECT_EQ(d[DropReason::kBadTag], 1u);
  EXPECT_EQ(d[DropReason::kNonFinite], 1u);
  EXPECT_EQ(d[DropReason::kBadValue], 2u);
  EXPECT_EQ(r.station.quality().dropped, 12u);
  EXPECT_EQ(r.station.quality().received, 0u);
  EXPECT_EQ(r.station.quality().success_rate, 0.0f);
  EXPECT_EQ(r.station.boundSession(), 0u) << "nothing malformed binds";

  r.robot.sendStatus(port, 1);
  r.settle();
  ASSERT_EQ(r.station.receive(in), Status::kOk);
  EXPECT_EQ(in.epoch, 1u);
}

TEST(UdpLink, AReceiveDrainsAtMostMaxDrainDatagrams) {
  hal::UdpLinkSettings s = loopbackSettings("station link");
  s.max_drain = 4;
  StationAndRawRobot r(s);
  r.bind();
  for (std::uint64_t id = 1; id <= 10; ++id) r.robot.sendStatus(r.station.localPort(), id);
  r.settle();
  hal::LinkStatus in;
  for (const std::uint32_t expected : {4u, 8u, 10u}) {
    ASSERT_EQ(r.station.receive(in), Status::kOk);
    EXPECT_EQ(in.epoch, expected);
  }
  EXPECT_EQ(r.station.receive(in), Status::kError);
}

TEST(UdpLink, SuccessRateReadsTheLoss) {
  LinkPair p;
  // The robot skips every 20th status: 5 % loss, 95 of every 100 periods fresh at the station.
  for (int k = 0; k < 300; ++k) {
    p.clock.now_ = k * hal::kMillisecond;
    ASSERT_EQ(p.station.send(command(1)), Status::kOk);
    ASSERT_TRUE(p.robot.waitReadable(kPatience));
    hal::LinkCommand c;
    ASSERT_EQ(p.robot.receive(c), Status::kOk);
    const bool lost = k % 20 == 19;
    if (!lost) {
      ASSERT_EQ(p.robot.send(status(1)), Status::kOk);
      ASSERT_TRUE(p.station.waitReadable(kPatience));
    }
    hal::LinkStatus s;
    EXPECT_EQ(p.station.receive(s), lost ? Status::kError : Status::kOk) << "tick " << k;
  }
  EXPECT_FLOAT_EQ(p.station.quality().success_rate, 0.95f);
  EXPECT_EQ(p.robot.quality().success_rate, 1.0f);
  EXPECT_EQ(p.station.quality().received, 285u + LinkPair::kHandshakeStatuses);
  EXPECT_EQ(p.station.quality().dropped, 0u) << "a lost message is a gap, not a drop";
}

TEST(UdpLink, AnInvalidPayloadIsRefusedNotSent) {
  LinkPair p;
  hal::LinkCommand c = command(1);
  c.offset_quaternion = {1.0, 1.0, 0.0, 0.0};
  EXPECT_EQ(p.station.send(c), Status::kError);
  c = command(1);
  c.base_twist[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.station.send(c), Status::kError);
  EXPECT_EQ(p.station.counters().refused, 2u);
  EXPECT_EQ(p.station.counters().sent, LinkPair::kHandshakeCommands);
  EXPECT_FALSE(p.robot.waitReadable(50 * hal::kMillisecond)) << "something was sent";
  ASSERT_EQ(p.station.send(command(2)), Status::kOk);
  ASSERT_TRUE(p.robot.waitReadable(kPatience));
  hal::LinkCommand in;
  ASSERT_EQ(p.robot.receive(in), Status::kOk);
  EXPECT_EQ(in.epoch, 2u);
}

TEST(UdpLink, SendAndReceiveAllocateNothing) {
  LinkPair p;
  hal::LinkCommand c;
  hal::LinkStatus s;
  std::size_t allocations = 0;
  int exchanged = 0;
  {
    AllocationGuard guard;
    for (int k = 0; k < 2000; ++k) {
      p.clock.now_ = k * hal::kMillisecond;
      (void)p.station.send(command(std::uint32_t(k)));
      (void)p.robot.waitReadable(kPatience);
      (void)p.robot.receive(c);
      (void)p.robot.send(status(std::uint32_t(k)));
      (void)p.station.waitReadable(kPatience);
      if (p.station.receive(s) == Status::kOk) ++exchanged;
      (void)p.station.quality();
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(exchanged, 2000);
}

/// One real-time run of both ends through the relay; what it measured.
struct RelayRun {
  hal::LinkQuality station;
  hal::LinkQuality robot;
  std::uint64_t station_unbound = 0, robot_unbound = 0;
  std::uint64_t stalls = 0;  ///< relay passes or test ticks the host delayed by over 15 ms
};

RelayRun runThroughRelay(Nanoseconds delay, int ticks) {
  sim::RelaySettings relay_settings;
  relay_settings.a_to_b.delay = delay;  // station → robot
  relay_settings.b_to_a.delay = delay;  // robot → station
  sim::UdpImpairmentRelay relay(relay_settings);
  hal::RealTimeClock clock;
  hal::UdpLinkSettings station_settings = loopbackSettings("station link");
  station_settings.peer_port = relay.portA();
  hal::UdpLinkSettings robot_settings = loopbackSettings("robot link");
  robot_settings.peer_port = relay.portB();
  hal::UdpStationLink station(station_settings, clock);
  hal::UdpRobotLink robot(robot_settings, clock);
  EXPECT_EQ(station.configure(), Status::kOk) << station.error();
  EXPECT_EQ(robot.configure(), Status::kOk) << robot.error();
  relay.setTarget(sim::Direction::kAToB, robot.localPort());
  relay.setTarget(sim::Direction::kBToA, station.localPort());
  EXPECT_EQ(station.activate(), Status::kOk);
  EXPECT_EQ(robot.activate(), Status::kOk);
  relay.start();

  RelayRun run;
  hal::LinkCommand c;
  hal::LinkStatus s;
  Nanoseconds next = clock.now();
  Nanoseconds last = next;
  for (int k = 0; k < ticks; ++k) {
    clock.sleepUntil(next);
    const Nanoseconds now = clock.now();
    if (now - last > sim::UdpImpairmentRelay::kStallThreshold) ++run.stalls;
    last = now;
    (void)station.send(command(1));
    (void)robot.receive(c);
    (void)robot.send(status(1));
    (void)station.receive(s);
    next += hal::kMillisecond;
  }
  relay.stop();
  run.station = station.quality();
  run.robot = robot.quality();
  run.station_unbound = station.counters().dropped[DropReason::kUnbound];
  run.robot_unbound = robot.counters().dropped[DropReason::kUnbound];
  run.stalls += relay.stalls();
  return run;
}

TEST(UdpLink, RoundTripThroughADelayingRelayApproachesTwiceTheDelay) {
  constexpr Nanoseconds kDelay = 20 * hal::kMillisecond;  // each way
  // Above 2 × delay: the ends read their socket once a tick (up to 1 ms each), the relay wakes late.
  const double low = hal::toSeconds(2 * kDelay);
  const double high = hal::toSeconds(2 * kDelay + 6 * hal::kMillisecond);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const RelayRun run = runThroughRelay(kDelay, 800);
    if (run.stalls != 0) {
      std::printf("attempt %d: the host stalled the run %llu times; its figures are discarded\n", attempt,
                  static_cast<unsigned long long>(run.stalls));
      continue;
    }
    std::printf("round trip: station %.3f ms, robot %.3f ms (2 × delay %.3f ms)\n", run.station.round_trip * 1e3,
                run.robot.round_trip * 1e3, low * 1e3);
    EXPECT_GE(run.station.round_trip, low);
    EXPECT_LE(run.station.round_trip, high);
    EXPECT_GE(run.robot.round_trip, low);
    EXPECT_LE(run.robot.round_trip, high);
    EXPECT_GT(run.station.received, 700u);
    EXPECT_GT(run.robot.received, 700u);
    // The handshake's first datagrams, before either end heard the other (§4.7), and nothing else.
    EXPECT_EQ(run.station.dropped, run.station_unbound);
    EXPECT_EQ(run.robot.dropped, run.robot_unbound);
    EXPECT_LE(run.station_unbound + run.robot_unbound, 200u) << "a handshake longer than five round trips";
    return;
  }
  GTEST_SKIP() << "three runs stalled by the host: nothing to measure";
}

}  // namespace
}  // namespace teleloco::test
