// The deployed loop paced by the arm (firmware/programs/arm_paced_loop.h), with the real driver
// against the arm emulator over loopback, in real time: time comes from the clock and the arm's
// new states, never from wake-ups (issue 22, §2). Junk on the state port — a third socket's
// datagrams at 20 per millisecond, the relay duplicating every state — starts no tick; an arm
// that powered off (its sockets closed) leaves a loop that still sleeps between ticks. The
// figures are counts of ticks against the arm's own states, which a loaded machine does not
// change by more than the margins below.

#include "firmware/programs/arm_paced_loop.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "hal/linux/realtime_clock.h"
#include "tests/support/arm_rig.h"
#include "tests/support/emulation.h"
#include "tests/support/panda.h"

namespace teleloco::test {
namespace {

/// What runPacedByArm drives: each tick reads the newest state and answers it (HoldingClient).
struct CountingExecutive {
  explicit CountingExecutive(HoldingClient& client) : client_(client) {}
  void tick() {
    hal::ArmState state;
    (void)client_.tick(state);
    ++ticks;
  }
  void recordWake(hal::Nanoseconds) {}
  HoldingClient& client_;
  std::uint64_t ticks = 0;
};

/// Sends `per_ms` junk datagrams to port every millisecond from a socket of its own until stopped.
class JunkSender {
 public:
  JunkSender(std::uint16_t port, int per_ms) : thread_([this, port, per_ms] { run(port, per_ms); }) {}
  ~JunkSender() {
    stop_ = true;
    thread_.join();
  }
  std::uint64_t sent() const { return sent_; }

 private:
  void run(std::uint16_t port, int per_ms) {
    net::FileDescriptor fd = net::openUdp(net::endpoint("127.0.0.1", 0));
    const sockaddr_in to = net::endpoint("127.0.0.1", port);
    std::array<std::uint8_t, 259> junk{};
    junk.fill(0x54);
    for (int ms = 0; ms < 60'000 && !stop_; ++ms) {  // bounded: a minute at most
      for (int i = 0; i < per_ms; ++i) sent_ += net::sendDatagram(fd.get(), junk, to) == 0;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread thread_;
};

/// Runs the paced loop for `ms` of real time.
programs::PacedRun runFor(CountingExecutive& executive, hal::UdpArm& arm, int ms) {
  const hal::Nanoseconds end = hal::monotonicNow() + ms * hal::kMillisecond;
  return programs::runPacedByArm(executive, arm, 1.0, [&] { return hal::monotonicNow() >= end; });
}

TEST(ArmPacedLoop, JunkAndDuplicatesOnTheStatePortStartNoTick) {
  if (underQemuUser()) GTEST_SKIP() << "a 1 kHz stream on the wall clock: qemu-user does not keep its pace";
  ArmRigOptions options;
  options.relay = true;
  options.relay_settings.b_to_a.duplicate_probability = 1.0;  // every state arrives twice
  ActiveArm a(options);
  a.client.run(50);
  CountingExecutive executive(a.client);
  const std::uint64_t states_before = a.arm.counters().states_accepted;
  std::uint64_t junk = 0;
  programs::PacedRun run;
  {
    JunkSender sender(a.arm.localUdpPort(), 20);
    run = runFor(executive, a.arm, 500);
    junk = sender.sent();
  }
  const std::uint64_t states = a.arm.counters().states_accepted - states_before;
  std::printf("500 ms: %llu ticks (%llu without a state), %llu states taken, %llu junk datagrams, %llu duplicates\n",
              static_cast<unsigned long long>(run.ticks), static_cast<unsigned long long>(run.unpaced),
              static_cast<unsigned long long>(states), static_cast<unsigned long long>(junk),
              static_cast<unsigned long long>(a.arm.counters().dropped[armwire::DropReason::kStale]));
  // Counts, not timings: a loaded machine sends less junk in 500 ms, never none.
  EXPECT_GT(junk, 2000u) << "the junk was not sent";
  EXPECT_GT(a.arm.counters().dropped[armwire::DropReason::kForeign], 1000u);
  // One tick per new state, and one per 1.5 ms without one: never one per wake-up.
  EXPECT_LE(run.ticks, states + run.unpaced + 1);
  EXPECT_LE(run.ticks, 600u) << "more ticks than the arm's 500 states and its unpaced ticks allow";
}

TEST(ArmPacedLoop, AnArmThatPoweredOffLeavesALoopThatStillSleeps) {
  if (underQemuUser()) GTEST_SKIP() << "real-time pacing: qemu-user does not keep it";
  ActiveArm a;
  a.client.run(50);
  a.rig.closeServer();  // no state comes again; the commands go to a closed port
  CountingExecutive executive(a.client);
  const programs::PacedRun run = runFor(executive, a.arm, 300);
  std::printf("300 ms with the arm off: %llu ticks, %llu receive errors, %llu send errors\n",
              static_cast<unsigned long long>(run.ticks),
              static_cast<unsigned long long>(a.arm.counters().receive_errors),
              static_cast<unsigned long long>(a.arm.counters().send_errors));
  // Each tick waits 1.5 ms for a state that never comes: about 200 ticks, never thousands.
  EXPECT_LE(run.ticks, 220u) << "the loop spun";
  EXPECT_GE(run.ticks, 20u) << "the loop stalled";  // loose: a loaded machine wakes it late
  EXPECT_EQ(run.unpaced, run.ticks);
}

}  // namespace
}  // namespace teleloco::test
