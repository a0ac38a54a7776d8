// can::openTransport and can::parseTransportSpec (docs/protocols.md §2.6): the specs accepted and
// what each gives, every malformed one refused with a message naming the spec and the fault,
// UDP ends opened from a spec on 127.0.0.1, and SocketCAN names reaching SocketCanTransport
// (which throws on this machine's kernel: no AF_CAN).

#include "hal/linux/can_transports.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hal/linux/realtime_clock.h"
#include "hal/linux/socket.h"
#include "hal/linux/socketcan.h"

namespace teleloco::test {
namespace {

using can::TransportSpec;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(CanTransportSpec, InterfaceNamesWithoutAColonAreSocketCan) {
  for (const char* name : {"vcan0", "can0", "can1", "slcan0", "a"}) {
    const TransportSpec s = can::parseTransportSpec(name);
    EXPECT_EQ(s.kind, TransportSpec::Kind::kSocketCan) << name;
    EXPECT_EQ(s.interface, name);
  }
  EXPECT_EQ(can::parseTransportSpec("fifteen_chars15").interface, "fifteen_chars15");
}

TEST(CanTransportSpec, UdpSpecsGiveBothEnds) {
  const TransportSpec s = can::parseTransportSpec("udp:47300:127.0.0.1:47301");
  EXPECT_EQ(s.kind, TransportSpec::Kind::kUdp);
  EXPECT_EQ(s.udp.local_address, "127.0.0.1") << "the peer is on loopback: bind loopback";
  EXPECT_EQ(s.udp.local_port, 47300);
  EXPECT_EQ(s.udp.peer_address, "127.0.0.1");
  EXPECT_EQ(s.udp.peer_port, 47301);
  EXPECT_EQ(can::parseTransportSpec("udp:1:127.20.30.40:2").udp.local_address, "127.0.0.1") << "all of 127/8";
  const TransportSpec remote = can::parseTransportSpec("udp:47300:192.168.10.20:47301");
  EXPECT_EQ(remote.udp.local_address, "0.0.0.0");
  EXPECT_EQ(remote.udp.peer_address, "192.168.10.20");
  const TransportSpec named = can::parseTransportSpec("udp:10.0.0.5:47300:10.0.0.6:65535");
  EXPECT_EQ(named.udp.local_address, "10.0.0.5");
  EXPECT_EQ(named.udp.local_port, 47300);
  EXPECT_EQ(named.udp.peer_address, "10.0.0.6");
  EXPECT_EQ(named.udp.peer_port, 65535);
  EXPECT_EQ(can::parseTransportSpec("udp:0:127.0.0.1:47301").udp.local_port, 0) << "0: an ephemeral port";
}

TEST(CanTransportSpec, EveryMalformedSpecIsRefusedNamingItAndTheFault) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "CAN transport '': empty; expected a SocketCAN interface (can0, vcan0) or udp:LOCAL_PORT:"},
      {"sixteen_chars_16", "CAN transport 'sixteen_chars_16': a SocketCAN interface name has at most 15 characters"},
      {"can 0", "CAN transport 'can 0': not a SocketCAN interface name"},
      {"can/0", "CAN transport 'can/0': not a SocketCAN interface name"},
      {"tcp:47300:127.0.0.1:47301", "CAN transport 'tcp:47300:127.0.0.1:47301': unknown transport 'tcp'"},
      {"UDP:47300:127.0.0.1:47301", "unknown transport 'UDP'"},
      {"udp:", "CAN transport 'udp:': expected udp:LOCAL_PORT:PEER_ADDRESS:PEER_PORT or "
               "udp:LOCAL_ADDRESS:LOCAL_PORT:PEER_ADDRESS:PEER_PORT: 3 or 4 fields after 'udp:', not 1"},
      {"udp:47300:127.0.0.1", "3 or 4 fields after 'udp:', not 2"},
      {"udp:a:b:47300:127.0.0.1:47301", "3 or 4 fields after 'udp:', not 5"},
      {"udp:x:127.0.0.1:47301",
       "CAN transport 'udp:x:127.0.0.1:47301': local port 'x' is not a port number in 0–65535"},
      {"udp::127.0.0.1:47301", "local port '' is not a port number in 0–65535"},
      {"udp:-1:127.0.0.1:47301", "local port '-1' is not a port number in 0–65535"},
      {"udp:+5:127.0.0.1:47301", "local port '+5' is not a port number in 0–65535"},
      {"udp:65536:127.0.0.1:47301", "local port '65536' is not a port number in 0–65535"},
      {"udp:047300:127.0.0.1:47301", "local port '047300' is not a port number in 0–65535"},
      {"udp:47300:127.0.0.1:0",
       "CAN transport 'udp:47300:127.0.0.1:0': peer port '0' is not a port number in 1–65535"},
      {"udp:47300:127.0.0.1:", "peer port '' is not a port number in 1–65535"},
      {"udp:47300:localhost:47301", "CAN transport 'udp:47300:localhost:47301': peer address 'localhost' is not an "
                                    "IPv4 address (a dotted quad such as 127.0.0.1)"},
      {"udp:47300:127.0.0:47301", "peer address '127.0.0' is not an IPv4 address"},
      {"udp:47300:256.0.0.1:47301", "peer address '256.0.0.1' is not an IPv4 address"},
      {"udp:127.0.0.1.1:47300:127.0.0.1:47301", "local address '127.0.0.1.1' is not an IPv4 address"},
      {"udp::47300:127.0.0.1:47301", "local address '' is not an IPv4 address"},
  };
  for (const auto& [spec, message] : cases) {
    try {
      (void)can::parseTransportSpec(spec);
      ADD_FAILURE() << "accepted '" << spec << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_TRUE(contains(e.what(), message)) << "spec '" << spec << "': " << e.what();
    }
    EXPECT_THROW((void)can::openTransport(spec), std::invalid_argument) << spec;
  }
}

TEST(CanTransportSpec, AUdpSpecOpensAUdpEndThatSendsToItsPeer) {
  const net::FileDescriptor peer = net::openUdp(net::endpoint("127.0.0.1", 0));
  const std::string peer_port = std::to_string(net::localPort(peer.get()));
  for (const std::string& spec : {"udp:0:127.0.0.1:" + peer_port, "udp:127.0.0.1:0:127.0.0.1:" + peer_port}) {
    const std::unique_ptr<can::Transport> t = can::openTransport(spec);
    auto* udp = dynamic_cast<can::UdpCanTransport*>(t.get());
    ASSERT_NE(udp, nullptr) << spec;
    EXPECT_NE(udp->localPort(), 0);
    can::Frame f;
    f.id = 0x080;
    ASSERT_EQ(t->send(f), can::SendResult::kOk) << spec;
    ASSERT_TRUE(net::waitReadable(peer.get(), 2 * hal::kSecond)) << spec;
    std::array<std::uint8_t, 64> buffer{};
    sockaddr_in from{};
    EXPECT_EQ(net::receiveDatagram(peer.get(), buffer, &from), 20) << spec;
    EXPECT_EQ(net::toString(from), "127.0.0.1:" + std::to_string(udp->localPort())) << "bound to loopback";
    EXPECT_EQ(buffer[0], 0x54);
    EXPECT_EQ(buffer[1], 0x43);
  }
}

TEST(CanTransportSpec, AUdpEndThatCannotBindThrowsNamingTheSpec) {
  const net::FileDescriptor taken = net::openUdp(net::endpoint("127.0.0.1", 0));
  const std::string spec = "udp:" + std::to_string(net::localPort(taken.get())) + ":127.0.0.1:47301";
  try {
    (void)can::openTransport(spec);
    FAIL() << "bound a port in use";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "CAN transport '" + spec + "': UDP 127.0.0.1:")) << e.what();
    EXPECT_TRUE(contains(e.what(), "bind")) << e.what();
  }
}

TEST(CanTransportSpec, AnInterfaceNameOpensSocketCan) {
  // With vcan0 up (the hil guest) this opens it; on a kernel without AF_CAN SocketCanTransport
  // says so — a runtime_error, not a malformed spec.
  try {
    const std::unique_ptr<can::Transport> t = can::openTransport("vcan0");
    EXPECT_NE(dynamic_cast<can::SocketCanTransport*>(t.get()), nullptr);
  } catch (const std::invalid_argument& e) {
    FAIL() << "refused as malformed: " << e.what();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "CAN interface vcan0: ")) << e.what();
    std::printf("no SocketCAN here: %s\n", e.what());
  }
}

}  // namespace
}  // namespace teleloco::test
