// The real arm driver (hal::UdpArm) against the arm emulator (sim::ArmServer in front of the
// ODE arm) over loopback UDP and TCP, with the impairment relay where the test needs loss,
// reordering or a burst. Loops are bounded in ticks; time bounds are checked only where the
// issue sets them, and loosely.

#include <arpa/inet.h>
#include <sys/socket.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "hal/linux/udp_arm.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/arm_rig.h"
#include "tests/support/panda.h"
#include "tests/support/emulation.h"

namespace teleloco::test {
namespace {

namespace aw = armwire;
using hal::Status;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(UdpArm, SettingsAreValidatedWithNameAndRange) {
  hal::RealTimeClock clock;
  hal::UdpArmSettings s;
  s.lost_state_limit = 1;
  try {
    hal::UdpArm arm(s, clock);
    FAIL() << "accepted lost_state_limit = 1";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "lost_state_limit")) << e.what();
    EXPECT_TRUE(contains(e.what(), "periods")) << e.what();
  }
  s = {};
  s.address = "arm.local";
  EXPECT_THROW(hal::UdpArm(s, clock), std::runtime_error);
  s = {};
  s.connect_timeout = 0;
  EXPECT_THROW(hal::UdpArm(s, clock), std::invalid_argument);
}

TEST(UdpArm, ConnectingToNobodyNamesDeviceStepAndCause) {
  net::FileDescriptor probe = net::listenTcp(net::endpoint("127.0.0.1", 0));
  const std::uint16_t port = net::localPort(probe.get());
  probe.reset();  // nobody listens there now
  hal::RealTimeClock clock;
  hal::UdpArmSettings s;
  s.name = "follower arm";
  s.port = port;
  hal::UdpArm arm(s, clock);
  EXPECT_EQ(arm.configure(), Status::kError);
  const std::string error = arm.error();
  EXPECT_TRUE(contains(error, "follower arm: connect:")) << error;
  EXPECT_TRUE(contains(error, "refused")) << error;
  EXPECT_EQ(arm.state(), hal::DeviceState::kUnconfigured);
}

/// A listener that answers one Connect with `reply` (or never answers).
class FakeArmListener {
 public:
  explicit FakeArmListener(bool answer, aw::ConnectReplyMessage reply = {})
      : listener_(net::listenTcp(net::endpoint("127.0.0.1", 0))) {
    thread_ = std::thread([this, answer, reply] {
      if (!net::waitReadable(listener_.get(), 2 * hal::kSecond)) return;
      net::FileDescriptor client(::accept(listener_.get(), nullptr, nullptr));
      std::array<std::uint8_t, aw::kConnectSize> request{};
      try {
        net::readExact(client.get(), request, hal::kSecond, "fake arm");
        if (answer) {
          std::array<std::uint8_t, aw::kConnectReplySize> buffer{};
          net::writeAll(client.get(), wire::ConstBytes(buffer).first(aw::encode(reply, buffer)), hal::kSecond, "fake arm");
        }
        (void)net::waitReadable(client.get(), 500 * hal::kMillisecond);  // until the client hangs up
      } catch (const std::exception&) {
      }
    });
  }
  ~FakeArmListener() { thread_.join(); }
  std::uint16_t port() const { return net::localPort(listener_.get()); }

 private:
  net::FileDescriptor listener_;
  std::thread thread_;
};

TEST(UdpArm, AnArmOfAnotherVersionIsAClearError) {
  FakeArmListener fake(true, aw::ConnectReplyMessage{aw::ConnectStatus::kIncompatibleVersion, 2, 0});
  hal::RealTimeClock clock;
  hal::UdpArmSettings s;
  s.port = fake.port();
  hal::UdpArm arm(s, clock);
  EXPECT_EQ(arm.configure(), Status::kError);
  EXPECT_TRUE(contains(arm.error(), "arm: connect: the arm at 127.0.0.1:")) << arm.error();
  EXPECT_TRUE(contains(arm.error(), "speaks protocol version 2, this controller 1")) << arm.error();
}

TEST(UdpArm, AnArmThatNeverAnswersTimesOut) {
  FakeArmListener fake(false);
  hal::RealTimeClock clock;
  hal::UdpArmSettings s;
  s.port = fake.port();
  s.connect_timeout = 50 * hal::kMillisecond;
  hal::UdpArm arm(s, clock);
  EXPECT_EQ(arm.configure(), Status::kError);
  EXPECT_TRUE(contains(arm.error(), "ConnectReply: no answer within the timeout")) << arm.error();
}

TEST(UdpArm, TheArmServesOneControllerAndTellsASecondOneItIsBusy) {
  ActiveArm first;
  hal::UdpArm second(first.rig.clientSettings(), first.clock);
  EXPECT_EQ(second.configure(), Status::kError);
  EXPECT_TRUE(contains(second.error(), "busy with another controller")) << second.error();
}

TEST(UdpArm, TheArmServerAnswersAConnectOfAnotherVersionWithItsOwn) {
  ArmRig rig(pandaModel(), {});
  net::FileDescriptor tcp = net::connectTcp(net::endpoint("127.0.0.1", rig.clientSettings().port), hal::kSecond);
  std::array<std::uint8_t, aw::kMaxMessageSize> buffer{};
  const std::size_t size = aw::encode(aw::ConnectMessage{7, 40000}, buffer);
  net::writeAll(tcp.get(), wire::ConstBytes(buffer).first(size), hal::kSecond, "test");
  net::readExact(tcp.get(), wire::Bytes(buffer).first(aw::kConnectReplySize), hal::kSecond, "test");
  aw::ConnectReplyMessage reply;
  ASSERT_EQ(aw::decode(wire::ConstBytes(buffer).first(aw::kConnectReplySize), reply), aw::DropReason::kNone);
  EXPECT_EQ(reply.status, aw::ConnectStatus::kIncompatibleVersion);
  EXPECT_EQ(reply.arm_version, aw::kVersion);
}

TEST(UdpArm, StreamsTheWorldArmAndAnswersEveryState) {
  if (test::underQemuUser()) GTEST_SKIP() << "a 1 kHz stream on the wall clock: qemu-user does not keep its pace";
  ActiveArm a;
  const ClientRun run = a.client.run(500);
  EXPECT_EQ(run.fault_ticks, 0);
  EXPECT_EQ(run.error_ticks, 0);
  EXPECT_EQ(run.backwards, 0);
  // The world's posture (0, 0.2, 0, −2.2, 0, 2.4, 0.785), held by the PD.
  EXPECT_NEAR(a.arm.armState().q[3], -2.2, 0.05);
  EXPECT_EQ(a.arm.armState().mode, aw::ArmMode::kTorque);
  EXPECT_GE(a.arm.counters().states_accepted, 450u);
  ASSERT_EQ(a.arm.deactivate(), Status::kOk) << a.arm.error();
  a.rig.stopServer();
  EXPECT_EQ(a.rig.server().mode(), aw::ArmMode::kIdle) << "stop returns the arm to its holding";
  EXPECT_GE(a.rig.server().counters().fresh_commands, 450u);
}

// The controller's safe output when it cannot trust its state (RobotSystem's release): the
// finished flag on the wire, and the arm holds itself; the driver then reports the arm out of
// torque control.
TEST(UdpArm, AReleaseHandsTheArmToItsOwnHolding) {
  if (test::underQemuUser()) GTEST_SKIP() << "a 1 kHz stream on the wall clock: qemu-user does not keep its pace";
  ActiveArm a;
  ASSERT_EQ(a.client.run(100).fault_ticks, 0);
  hal::ArmState state;
  ASSERT_EQ(a.arm.read(state), Status::kOk);
  const std::uint64_t answered = state.sequence;  // the client's last command echoed it
  for (int i = 0; i < 100 && state.sequence == answered; ++i) {  // a state not answered yet
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    ASSERT_EQ(a.arm.read(state), Status::kOk);
  }
  hal::ArmCommand release;
  release.sequence = state.sequence;
  release.release = true;
  ASSERT_EQ(a.arm.write(release), Status::kOk);
  bool out_of_torque = false;
  for (int i = 0; i < 200 && !out_of_torque; ++i) {  // ≤ 200 ms; the arm takes it next cycle
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_EQ(a.arm.read(state), Status::kOk);
    out_of_torque = (state.faults & hal::kFaultDriveError) != 0;
  }
  EXPECT_TRUE(out_of_torque) << "the arm left torque control";
  EXPECT_EQ(a.arm.armState().mode, aw::ArmMode::kIdle) << "idle, not a reflex: it was asked to";
  EXPECT_NEAR(a.arm.armState().q[3], -2.2, 0.05) << "and holds itself where it was";
  // A recovery takes it back into torque control (the robot's re-take at the operator's engage).
  ASSERT_EQ(a.arm.recover(), Status::kOk) << a.arm.error();
  EXPECT_EQ(a.arm.armState().mode, aw::ArmMode::kTorque);
  EXPECT_EQ(a.client.run(100).fault_ticks, 0);
  ASSERT_EQ(a.arm.deactivate(), Status::kOk) << a.arm.error();
}

// The malformed states come from where the arm's do: through the relay, whose arm-side socket
// forwards whatever it is sent (a state from anywhere else is foreign: the next test).
TEST(UdpArm, MalformedStatesAreCountedByReasonAndNeverApplied) {
  ArmRigOptions options;
  options.relay = true;
  ActiveArm a(options);
  a.client.run(50);
  net::FileDescriptor attacker = net::openUdp(net::endpoint("127.0.0.1", 0));
  const sockaddr_in target = net::endpoint("127.0.0.1", a.rig.relay()->portB());
  auto poisoned = [&] {  // would jump far ahead and move the arm, were it applied
    aw::StateMessage m = a.arm.armState();
    m.id += 100000;
    m.q.fill(9.0);
    std::vector<std::uint8_t> b(aw::kStateSize);
    (void)aw::encode(m, b);
    return b;
  };
  auto reseal = [](std::vector<std::uint8_t>& b) {
    wire::putU32(b, b.size() - 4, wire::crc32(wire::ConstBytes(b).first(b.size() - 4)));
  };
  struct Case {
    aw::DropReason reason;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Case> cases;
  { auto b = poisoned(); b.resize(100); cases.push_back({aw::DropReason::kShort, b}); }
  { auto b = poisoned(); b.push_back(0); cases.push_back({aw::DropReason::kLong, b}); }
  // Longer than the client's buffer: it arrives truncated, and is judged as the decoder judges
  // any frame — its header first, then its length (1400 bytes: the relay carries up to 1500).
  { auto b = poisoned(); b.resize(1400, 0x54); cases.push_back({aw::DropReason::kLong, b}); }
  { std::vector<std::uint8_t> b(1400, 0x54); cases.push_back({aw::DropReason::kBadMagic, b}); }
  { auto b = poisoned(); b[2] = 2; reseal(b); cases.push_back({aw::DropReason::kBadVersion, b}); }
  { auto b = poisoned(); b[100] ^= 0xFF; cases.push_back({aw::DropReason::kBadChecksum, b}); }
  { auto b = poisoned(); wire::putF64(b, 22, std::numeric_limits<double>::quiet_NaN()); reseal(b);
    cases.push_back({aw::DropReason::kNonFinite, b}); }
  { auto b = poisoned(); b[0] = 0; reseal(b); cases.push_back({aw::DropReason::kBadMagic, b}); }
  { auto b = poisoned(); b[250] = 7; reseal(b); cases.push_back({aw::DropReason::kBadValue, b}); }

  for (const Case& c : cases) {
    const std::uint64_t before = a.arm.counters().dropped[c.reason];
    ASSERT_EQ(net::sendDatagram(attacker.get(), c.bytes, target), 0);
    bool counted = false;
    a.client.run(20, [&](const hal::ArmState& state) {
      EXPECT_NE(state.q[0], 9.0) << "a malformed state was applied";
      counted = a.arm.counters().dropped[c.reason] == before + 1;
      return !counted;
    });
    EXPECT_TRUE(counted) << aw::toString(c.reason);
  }
  EXPECT_LT(a.arm.armState().id, 100000u) << "a malformed state's id was taken";
  EXPECT_EQ(a.arm.counters().link_lost, 0u);
}

// A well-formed state with a far-ahead id from another socket than the arm's: foreign, never taken
// (it would make every real state stale), whatever it holds; and so for the arm, a command from
// another socket than the client's.
TEST(UdpArm, StatesAndCommandsFromAnotherSocketAreForeign) {
  ActiveArm a;
  a.client.run(50);
  net::FileDescriptor attacker = net::openUdp(net::endpoint("127.0.0.1", 0));
  aw::StateMessage forged = a.arm.armState();
  forged.id += 1u << 30;
  forged.q.fill(9.0);
  std::vector<std::uint8_t> b(aw::kStateSize);
  (void)aw::encode(forged, b);
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(net::sendDatagram(attacker.get(), b, net::endpoint("127.0.0.1", a.arm.localUdpPort())), 0);
  }
  aw::CommandMessage poison{a.arm.armState().id, {}, 0};
  poison.tau.fill(80.0);
  std::vector<std::uint8_t> c(aw::kCommandSize);
  (void)aw::encode(poison, c);
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(net::sendDatagram(attacker.get(), c, net::endpoint("127.0.0.1", a.rig.server().udpPort())), 0);
  }
  const ClientRun run = a.client.run(100, [&](const hal::ArmState& state) {
    EXPECT_NE(state.q[0], 9.0) << "a forged state was applied";
    return true;
  });
  a.rig.stopServer();
  EXPECT_EQ(a.arm.counters().dropped[aw::DropReason::kForeign], 10u);
  EXPECT_LT(a.arm.armState().id, 1u << 30) << "the forged id was taken";
  EXPECT_EQ(a.arm.counters().link_lost, 0u) << "the real states went on being taken";
  EXPECT_EQ(a.rig.server().counters().dropped[aw::DropReason::kForeign], 10u);
  EXPECT_EQ(a.rig.server().counters().clipped, 0u) << "the 80 N·m poison would have been clipped on joints 5–7";
  EXPECT_EQ(run.fault_ticks, 0);
}

// The malformed commands reach the arm from where the client's do: through the relay.
TEST(UdpArm, MalformedCommandsAreCountedByTheArmAndNeverApplied) {
  ArmRigOptions options;
  options.relay = true;
  ActiveArm a(options);
  a.client.run(50);
  net::FileDescriptor attacker = net::openUdp(net::endpoint("127.0.0.1", 0));
  const sockaddr_in target = net::endpoint("127.0.0.1", a.rig.relay()->portA());
  std::vector<std::uint8_t> b(aw::kCommandSize);
  aw::CommandMessage poison{a.arm.armState().id, {}, 0};
  poison.tau.fill(80.0);
  (void)aw::encode(poison, b);
  b[20] ^= 0x10;  // checksum no longer matches
  ASSERT_EQ(net::sendDatagram(attacker.get(), b, target), 0);
  (void)aw::encode(poison, b);
  b.resize(40);
  ASSERT_EQ(net::sendDatagram(attacker.get(), b, target), 0);
  a.client.run(100);
  a.rig.stopServer();
  const auto& dropped = a.rig.server().counters().dropped;
  EXPECT_EQ(dropped[aw::DropReason::kBadChecksum], 1u);
  EXPECT_EQ(dropped[aw::DropReason::kShort], 1u);
  EXPECT_EQ(a.rig.server().counters().clipped, 0u) << "the 80 N·m poison would have been clipped on joints 5–7";
}

TEST(UdpArm, ReadAndWriteAllocateNothing) {
  ActiveArm a;
  a.client.run(20);
  hal::ArmState state;
  std::size_t allocations = 0;
  {
    AllocationGuard guard;
    for (int i = 0; i < 2000; ++i) {
      (void)a.arm.waitForState(2 * hal::kMillisecond);
      (void)a.client.tick(state);
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(a.arm.counters().commands_sent, 1900u);
}

// The arm emulator on hostile TCP input (issue 22, §6): a Connect with a bad checksum, a Connect
// naming UDP port 0 and a Request with a bad checksum each close the connection, counted by
// reason — they used to crash it (the buffer was emptied under the loop that consumed it) — and
// a connection that never says Connect is closed after connect_cycles, so it cannot hold the arm.
TEST(ArmServer, HostileTcpInputClosesTheConnectionAndNeverCrashes) {
  HeldPlant plant;
  sim::ArmServerSettings settings;
  settings.port = 0;
  settings.connect_cycles = 50;
  sim::ArmServer server(settings, plant);
  std::array<std::uint8_t, aw::kMaxMessageSize> buffer{};
  const auto connectAndSend = [&](const std::vector<std::uint8_t>& bytes) {
    net::FileDescriptor tcp = net::connectTcp(net::endpoint("127.0.0.1", server.tcpPort()), hal::kSecond);
    net::writeAll(tcp.get(), bytes, hal::kSecond, "test");
    for (int i = 0; i < 200; ++i) {  // bounded: the server reads what arrived, then closes
      server.applyCommands();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    EXPECT_FALSE(server.connected());
    std::array<std::uint8_t, 64> rest{};
    return ::recv(tcp.get(), rest.data(), rest.size(), MSG_DONTWAIT);  // 0: the server closed it
  };
  const auto encoded = [&](auto message) {
    const std::size_t n = aw::encode(message, buffer);
    return std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + std::ptrdiff_t(n));
  };
  std::vector<std::uint8_t> connect = encoded(aw::ConnectMessage{aw::kVersion, 47999});
  connect[7] ^= 0x01;  // the checksum no longer matches
  EXPECT_EQ(connectAndSend(connect), 0);
  EXPECT_EQ(server.counters().dropped[aw::DropReason::kBadChecksum], 1u);
  EXPECT_EQ(connectAndSend(encoded(aw::ConnectMessage{aw::kVersion, 0})), 0);
  EXPECT_EQ(server.counters().dropped[aw::DropReason::kBadValue], 1u);
  std::vector<std::uint8_t> both = encoded(aw::ConnectMessage{aw::kVersion, 47999});
  std::vector<std::uint8_t> request = encoded(aw::RequestMessage{1, aw::RequestKind::kStartTorque});
  ASSERT_EQ(request.size(), aw::kRequestSize);
  request.back() ^= 0x01;  // the checksum no longer matches
  both.insert(both.end(), request.begin(), request.end());
  EXPECT_EQ(connectAndSend(both), long(aw::kConnectReplySize)) << "the Connect answered, then closed";
  EXPECT_EQ(server.counters().dropped[aw::DropReason::kBadChecksum], 2u);
  // A silent connection: closed after connect_cycles; the next controller gets the arm.
  EXPECT_EQ(connectAndSend({}), 0);
  EXPECT_EQ(server.counters().connect_timeouts, 1u);
  EXPECT_EQ(server.mode(), aw::ArmMode::kIdle);
}

TEST(ArmServer, ACycleAllocatesNothingAndAppliesTheNewestFreshCommand) {
  HeldPlant plant;
  sim::ArmServerSettings settings;
  settings.port = 0;
  sim::ArmServer server(settings, plant);
  // The controller's side by hand, in this one thread: the server's TCP handling never blocks.
  net::FileDescriptor udp = net::openUdp(net::endpoint("127.0.0.1", 0));
  net::FileDescriptor tcp = net::connectTcp(net::endpoint("127.0.0.1", server.tcpPort()), hal::kSecond);
  std::array<std::uint8_t, aw::kMaxMessageSize> buffer{};
  auto sendTcp = [&](auto message) {
    const std::size_t n = aw::encode(message, buffer);
    net::writeAll(tcp.get(), wire::ConstBytes(buffer).first(n), hal::kSecond, "test");
  };
  sendTcp(aw::ConnectMessage{aw::kVersion, net::localPort(udp.get())});
  for (int i = 0; i < 50 && !server.connected(); ++i) server.applyCommands();
  sendTcp(aw::RequestMessage{1, aw::RequestKind::kStartTorque});
  for (int i = 0; i < 200 && server.mode() != aw::ArmMode::kTorque; ++i) {
    server.applyCommands();
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  ASSERT_EQ(server.mode(), aw::ArmMode::kTorque);
  EXPECT_EQ(plant.applied[0], 1.0) << "idle: the holding torque";

  const sockaddr_in arm = net::endpoint("127.0.0.1", server.udpPort());
  std::array<std::uint8_t, aw::kMaxMessageSize + 1> received{};
  std::size_t allocations = 0;
  std::uint64_t echoed = 0;
  {
    AllocationGuard guard;
    for (int cycle = 0; cycle < 1000; ++cycle) {
      server.sendState(cycle * hal::kMillisecond);
      aw::StateMessage state;
      for (int spin = 0; spin < 1000; ++spin) {  // loopback delivers within microseconds
        const long n = net::receiveDatagram(udp.get(), received);
        if (n > 0 && aw::decode(wire::ConstBytes(received).first(std::size_t(n)), state) == aw::DropReason::kNone) break;
      }
      // An old command first, then the answer: the answer wins, the old one is stale.
      aw::CommandMessage old{state.id - 5, {}, 0};
      old.tau.fill(-1.0);
      aw::CommandMessage answer{state.id, {}, 0};
      answer.tau.fill(double(cycle % 7));
      std::array<std::uint8_t, aw::kCommandSize> out{};
      (void)aw::encode(old, out);
      (void)net::sendDatagram(udp.get(), out, arm);
      (void)aw::encode(answer, out);
      (void)net::sendDatagram(udp.get(), out, arm);
      server.applyCommands();
      if (plant.applied[0] == double(cycle % 7)) ++echoed;
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(echoed, 1000u);
  EXPECT_EQ(server.counters().missed_commands, 0u);
  EXPECT_GE(server.counters().dropped[aw::DropReason::kStale], 999u);
  EXPECT_EQ(server.successRate(), 1.0f);
}

}  // namespace
}  // namespace teleloco::test
