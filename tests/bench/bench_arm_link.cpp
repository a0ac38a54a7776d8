// The arm protocol over loopback: the driver's per-tick cost (read + write with a state
// pending) and the round trip from the arm sending a state to the arm holding the command that
// answers it — in one thread (the sockets and both codecs) and with the client in its own
// thread, woken by the datagram as in the deployed loop. The vendor's budget for the whole round
// trip, controller compute included, is 1 ms.

#include <atomic>
#include <thread>

#include "hal/linux/realtime_clock.h"
#include "hal/linux/udp_arm.h"
#include "sim_hal/devices/arm_server.h"
#include "tests/bench/latency_stats.h"
#include "tests/support/arm_rig.h"

namespace teleloco::bench {
namespace {

namespace aw = armwire;

/// A connected, active client and its arm, driven by hand afterwards.
struct Link {
  test::HeldPlant plant;  // the benchmark measures the link, not the physics
  sim::ArmServer server{serverSettings(), plant};
  hal::RealTimeClock clock;
  hal::UdpArm arm{clientSettings(), clock};

  Link() {
    // Bring-up blocks the client: the arm runs its cycle meanwhile in a helper thread.
    std::atomic<bool> up{false};
    std::thread cycle([&] {
      for (int i = 0; i < 5000 && !up; ++i) {
        server.applyCommands();
        server.sendState(clock.now());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
    const bool ok = arm.configure() == hal::Status::kOk && arm.activate() == hal::Status::kOk;
    up = true;
    cycle.join();
    if (!ok) throw std::runtime_error(arm.error());
  }
  static sim::ArmServerSettings serverSettings() {
    sim::ArmServerSettings s;
    s.port = 0;
    s.lost_command_limit = 1000;  // the benchmark pauses between iterations
    return s;
  }
  hal::UdpArmSettings clientSettings() const {
    hal::UdpArmSettings s;
    s.name = "bench arm";
    s.port = server.tcpPort();
    s.local_address = "127.0.0.1";
    s.lost_state_limit = 1000;
    return s;
  }
  /// Runs the arm's cycle when a datagram waits, spinning on a non-blocking poll until it has
  /// applied a fresh command (at most 1 s): the arm side's wake-up stays out of the figure, and
  /// no empty cycle counts toward the reflex — a client thread woken late once would otherwise
  /// end the stream for good. Ends the benchmark with an error if no command came.
  void awaitCommand(benchmark::State& state) {
    const std::uint64_t before = server.counters().fresh_commands;
    const hal::Nanoseconds deadline = clock.now() + hal::kSecond;
    while (server.counters().fresh_commands == before && clock.now() < deadline) {
      if (server.waitForCommand(0)) server.applyCommands();
    }
    if (server.counters().fresh_commands == before) state.SkipWithError("the arm applied no command within 1 s");
  }
  void answer() {
    hal::ArmState state;
    (void)arm.read(state);
    hal::ArmCommand command;
    command.tau = state.q;
    command.sequence = state.sequence;
    (void)arm.write(command);
  }
};

void clientTick(benchmark::State& state) {
  Link link;
  timeEachCall(
      state, "UdpArm read + write (state pending)",
      [&] {
        link.server.sendState(link.clock.now());
        (void)link.arm.waitForState(hal::kMillisecond);
      },
      [&] { link.answer(); });
}

void roundTripOneThread(benchmark::State& state) {
  Link link;
  timeEachCall(state, "round trip, one thread", [&] {
    link.server.sendState(link.clock.now());
    (void)link.arm.waitForState(hal::kMillisecond);
    link.answer();
    link.awaitCommand(state);
  });
}

void roundTripTwoThreads(benchmark::State& state) {
  Link link;
  std::atomic<bool> stop{false};
  std::thread client([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      if (link.arm.waitForState(10 * hal::kMillisecond)) link.answer();
    }
  });
  timeEachCall(state, "round trip, client thread woken", [&] {
    link.server.sendState(link.clock.now());
    link.awaitCommand(state);
  });
  stop = true;
  client.join();
}

BENCHMARK(clientTick)->Iterations(20000)->Unit(benchmark::kMicrosecond);
BENCHMARK(roundTripOneThread)->Iterations(20000)->Unit(benchmark::kMicrosecond);
BENCHMARK(roundTripTwoThreads)->Iterations(20000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace teleloco::bench

int main(int argc, char** argv) { return teleloco::bench::runBenchmarks(argc, argv); }
