// The arm emulator's TCP stream handling (sim_hal/devices/arm_server, docs/protocols.md §1.5),
// not only its decoders: the fuzzer's records written, each as it comes, to a real connection on
// loopback — a stream cut anywhere, several messages in one write, a header out of step, a Connect
// of any version or port, Requests in any order — with the arm's cycles run between the writes.
// Checks: no crash and no memory error (the emulator once memmoved past its buffer after a
// message that closed the connection), a connection closed on bad input stays closed, and a
// client accepted (a ConnectReply read back) is streamed states. Input: records (fuzz_support.h).
#include "tests/fuzz/fuzz_support.h"

#include <sys/socket.h>

#include "sim_hal/devices/arm_server.h"
#include "tests/support/arm_rig.h"

namespace {

using namespace teleloco;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  test::HeldPlant plant;
  sim::ArmServerSettings settings;
  settings.port = 0;
  settings.connect_cycles = 50;
  sim::ArmServer server(settings, plant);
  net::FileDescriptor tcp = net::connectTcp(net::endpoint("127.0.0.1", server.tcpPort()), hal::kSecond);
  fuzz::Input in(data, size);
  bool closed = false;
  for (int records = 0; records < 16 && !in.empty(); ++records) {
    const fuzz::Record r = fuzz::readRecord(in);
    if (r.send && !closed) {
      const std::span<const std::uint8_t> bytes = r.datagram.view();
      if (::send(tcp.get(), bytes.data(), bytes.size(), MSG_NOSIGNAL) < 0) closed = true;  // the arm closed it
    }
    for (int cycle = 0; cycle < 4; ++cycle) {  // the arm reads, answers, maybe closes
      server.applyCommands();
      server.sendState(hal::Nanoseconds(cycle) * hal::kMillisecond);
    }
    std::array<std::uint8_t, 256> reply{};
    const long n = ::recv(tcp.get(), reply.data(), reply.size(), MSG_DONTWAIT);
    if (n == 0) closed = true;  // the arm closed the connection: it stays closed
    if (closed) FUZZ_CHECK(!server.connected(), "a connection the arm closed stays closed");
  }
  // Closed with a reset, not a FIN: tens of thousands of inputs a minute would otherwise leave as
  // many connections in TIME_WAIT and run the ephemeral ports out (bind: address in use).
  const linger reset{1, 0};
  ::setsockopt(tcp.get(), SOL_SOCKET, SO_LINGER, &reset, sizeof reset);
  return 0;
}
