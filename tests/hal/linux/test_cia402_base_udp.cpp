// The CiA 402 base driver (hal::Cia402Base) against the four emulated drives (sim::Cia402Drives)
// over CAN over UDP (docs/protocols.md §2.6): two can::UdpCanTransport ends on 127.0.0.1, in the
// lockstep of the in-memory bus's tests (tests/support/udp_can_rig.h). Bring-up, a wheel command
// reaching the drives and the measured speed coming back, every frame delivered — the run equal,
// step for step, to the same run on the in-memory bus — and the heartbeat-lost fault when the
// drives' end goes silent.

#include <gtest/gtest.h>

#include <cstdio>

#include "tests/support/alloc_guard.h"
#include "tests/support/base_rig.h"
#include "tests/support/udp_can_rig.h"

namespace teleloco::test {
namespace {

namespace co = canopen;

/// Nothing lost or malformed between the two ends, and no read gave up waiting.
void expectCleanLink(const UdpBaseRig& rig) {
  for (const can::UdpCanTransport* end : {&rig.bus.drives_socket, &rig.bus.base_socket}) {
    EXPECT_EQ(end->counters().dropped.total(), 0u);
    EXPECT_EQ(end->counters().foreign + end->counters().skipped + end->counters().receive_errors, 0u);
    EXPECT_EQ(end->counters().queue_full + end->counters().send_errors + end->counters().refused, 0u);
    EXPECT_EQ(end->status().rx_overflow, 0u);
  }
  EXPECT_EQ(rig.bus.drives_end.late() + rig.bus.base_end.late(), 0u);
  std::printf("lockstep: %llu reads waited for a datagram in flight\n",
              static_cast<unsigned long long>(rig.bus.drives_end.waits() + rig.bus.base_end.waits()));
}

TEST(Cia402BaseOverUdp, BringsTheDrivesUpAndTheWheelsFollowTheCommandAndReportBack) {
  UdpBaseRig rig;
  ASSERT_TRUE(rig.bringUp()) << rig.base.error();
  EXPECT_TRUE(rig.allDrives(co::PowerState::kOperationEnabled));
  for (int w = 0; w < 4; ++w) {
    EXPECT_EQ(rig.drives.nmtState(w), co::NmtState::kOperational);
    EXPECT_EQ(rig.drives.modeDisplay(w), co::kModeProfileVelocity);
  }
  std::printf("bring-up over UDP: %.0f ms of simulated time, %llu frames sent by the driver\n",
              hal::toSeconds(rig.clock.now()) * 1e3,
              static_cast<unsigned long long>(rig.base.counters().frames_sent));
  hal::BaseState state;
  for (int i = 0; i < 25; ++i) state = rig.cycle(4.0);  // 100 ms at 40 rad/s² reach 4 rad/s
  EXPECT_EQ(state.faults, 0u) << hal::toString(rig.base.fault());
  for (int w = 0; w < 4; ++w) {
    EXPECT_NEAR(rig.drives.commandedSpeed(w), 4.0, 0.05) << "the command reached drive " << w;
    EXPECT_NEAR(rig.wheels.speeds()[std::size_t(w)], 4.0, 0.05);
    EXPECT_NEAR(state.wheel_velocity[std::size_t(w)], 4.0, 0.05) << "the measured speed came back, wheel " << w;
  }
  for (int i = 0; i < 50; ++i) state = rig.cycle(-2.0);
  EXPECT_NEAR(state.wheel_velocity[3], -2.0, 1e-3);
  // Every frame sent arrived: the driver's (read by the drives at their next step), the drives'.
  rig.step();
  EXPECT_EQ(rig.bus.base_socket.counters().sent, rig.base.counters().frames_sent);
  EXPECT_EQ(rig.bus.drives_socket.counters().received, rig.bus.base_socket.counters().sent);
  EXPECT_EQ(rig.base.counters().frames_received, rig.bus.base_socket.counters().received);
  EXPECT_EQ(rig.base.counters().malformed + rig.base.counters().unexpected, 0u);
  expectCleanLink(rig);
}

TEST(Cia402BaseOverUdp, TheRunEqualsTheSameRunOnTheInMemoryBus) {
  UdpBaseRig udp;
  BaseRig memory;
  ASSERT_TRUE(udp.bringUp()) << udp.base.error();
  ASSERT_TRUE(memory.bringUp()) << memory.base.error();
  EXPECT_EQ(udp.clock.now(), memory.clock.now()) << "bring-up took the same simulated time";
  hal::BaseState over_udp;
  hal::BaseState in_memory;
  for (int i = 0; i < 200; ++i) {
    const double speed = i < 100 ? 5.0 : -3.0;
    over_udp = udp.cycle(speed);
    in_memory = memory.cycle(speed);
    ASSERT_EQ(over_udp.wheel_velocity, in_memory.wheel_velocity) << "cycle " << i;
  }
  EXPECT_EQ(udp.base.wheelPositions(), memory.base.wheelPositions());
  EXPECT_EQ(udp.base.counters().frames_sent, memory.base.counters().frames_sent);
  EXPECT_EQ(udp.base.counters().frames_received, memory.base.counters().frames_received);
  EXPECT_EQ(udp.base.counters().tpdos, memory.base.counters().tpdos);
  EXPECT_EQ(udp.base.fault(), hal::BaseFault::kNone);
  expectCleanLink(udp);
}

TEST(Cia402BaseOverUdp, TheDrivesEndGoingSilentIsAHeartbeatLostFaultAndBothSidesStop) {
  hal::Cia402BaseSettings settings;
  settings.stale_timeout = 400 * hal::kMillisecond;  // so that the heartbeat supervision speaks first
  UdpBaseRig rig(settings);
  ASSERT_TRUE(rig.bringUp()) << rig.base.error();
  for (int i = 0; i < 40; ++i) (void)rig.cycle(5.0);
  ASSERT_EQ(rig.base.fault(), hal::BaseFault::kNone);
  rig.bus.drives_end.cut();  // the emulator's end: nothing sent, nothing read from now on
  const hal::Nanoseconds cut_at = rig.clock.now();
  double report_ms = -1.0;
  for (int i = 0; i < 100 && report_ms < 0; ++i) {  // 500 ms
    if (rig.cycle(5.0).faults != 0) report_ms = hal::toSeconds(rig.clock.now() - cut_at) * 1e3;
  }
  std::printf("drives' end silent: %s after %.0f ms\n", hal::toString(rig.base.fault()), report_ms);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kHeartbeatLost);
  EXPECT_GE(rig.base.faultWheel(), 0);
  // heartbeat_timeout (150 ms) from the last heartbeat, which came up to 50 ms before the cut.
  EXPECT_GE(report_ms, 100.0);
  EXPECT_LE(report_ms, 160.0);
  // The drives heard no controller heartbeat either: their consumer time stopped them.
  for (int i = 0; i < 20; ++i) (void)rig.cycle(5.0);
  EXPECT_TRUE(rig.allDrives(co::PowerState::kQuickStopActive) || rig.allDrives(co::PowerState::kSwitchOnDisabled));
  for (int w = 0; w < 4; ++w) EXPECT_GT(rig.drives.counters(w).heartbeat_timeouts, 0u);
  // The driver's frames to the silent end still left without an error: UDP cannot tell.
  EXPECT_EQ(rig.base.counters().send_errors + rig.base.counters().queue_full, 0u);
  EXPECT_EQ(rig.bus.base_end.late(), 0u);
}

TEST(Cia402BaseOverUdp, ReadAndWriteAllocateNothing) {
  UdpBaseRig rig;
  ASSERT_TRUE(rig.bringUp()) << rig.base.error();
  std::size_t allocations = 0;
  {
    AllocationGuard guard;
    for (int i = 0; i < 1000; ++i) (void)rig.cycle(i % 2 ? 3.0 : -3.0);
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kNone);
  expectCleanLink(rig);
}

}  // namespace
}  // namespace teleloco::test
