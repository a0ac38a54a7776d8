// The CiA 402 base driver (hal::Cia402Base) against four emulated drives (sim::Cia402Drives) on
// the in-memory CAN bus, in lockstep: the driver's waits sleep on a SimClock whose every
// millisecond steps the drives, so bring-up, the cycle and every injected fault run
// deterministically, in simulated time. The same driver runs over SocketCAN on vcan0 in the
// hardware-in-the-loop stage.

#include "hal/linux/cia402_base.h"
#include "hal/linux/realtime_clock.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sim_hal/devices/memory_can_bus.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/base_rig.h"

namespace teleloco::test {
namespace {

namespace co = canopen;
using hal::Status;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// Brings the rig up; the test fails with the driver's message otherwise.
void bringUp(BaseRig& rig) { ASSERT_TRUE(rig.bringUp()) << rig.base.error(); }

/// Cycles until the driver reports a fault (at most `cycles`); the time it took [ms], or −1.
double cyclesUntilFault(BaseRig& rig, int cycles, double speed) {
  const hal::Nanoseconds start = rig.clock.now();
  for (int i = 0; i < cycles; ++i) {
    if (rig.cycle(speed).faults != 0) return hal::toSeconds(rig.clock.now() - start) * 1e3;
  }
  return -1.0;
}

TEST(Cia402Base, TheBusLoadIsComputedAndAOneKilohertzCycleRefused) {
  const hal::Cia402BaseSettings defaults;
  // 4 × (115 + 115 + 95) bits every 5 ms, plus 65-bit heartbeats: 4 every 50 ms and 1 every 20 ms.
  EXPECT_NEAR(hal::busLoad(defaults), (1300 / 5e-3 + 65 * (4 / 0.05 + 1 / 0.02)) / 1e6, 1e-12);
  EXPECT_LT(hal::busLoad(defaults), 0.3);
  hal::Cia402BaseSettings fast;
  fast.cycle = hal::kMillisecond;
  fast.stale_timeout = 10 * hal::kMillisecond;
  sim::MemoryCanBus bus;
  hal::RealTimeClock clock;
  try {
    hal::Cia402Base base(fast, bus.endpoint(1), clock);
    FAIL() << "a 1 kHz cycle was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "bus load would be 131 %")) << e.what();
  }
}

TEST(Cia402Base, BringsFourDrivesToOperationEnabledInProfileVelocity) {
  BaseRig rig;
  bringUp(rig);
  EXPECT_TRUE(rig.allDrives(co::PowerState::kOperationEnabled));
  for (int w = 0; w < 4; ++w) {
    EXPECT_EQ(rig.drives.modeDisplay(w), co::kModeProfileVelocity);
    EXPECT_EQ(rig.drives.nmtState(w), co::NmtState::kOperational);
  }
  std::printf("bring-up of four drives: %.0f ms of simulated time, %llu frames sent\n",
              hal::toSeconds(rig.clock.now()) * 1e3, static_cast<unsigned long long>(rig.base.counters().frames_sent));
  EXPECT_LT(rig.clock.now(), hal::kSecond);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kNone);
}

TEST(Cia402Base, DrivesTheWheelsThroughTheDrivesRampAndReadsThemBack) {
  BaseRig rig;
  bringUp(rig);
  hal::BaseState state;
  for (int i = 0; i < 25; ++i) state = rig.cycle(4.0);  // 100 ms at 40 rad/s² reach 4 rad/s
  EXPECT_EQ(state.faults, 0u);
  for (int w = 0; w < 4; ++w) {
    EXPECT_NEAR(rig.drives.commandedSpeed(w), 4.0, 0.05) << "wheel " << w;
    EXPECT_NEAR(state.wheel_velocity[std::size_t(w)], 4.0, 0.05) << "wheel " << w;
  }
  // Odometry from position actual: ½·4·0.1 on the ramp, then 4 rad/s for the rest.
  const double turned = 0.5 * 4.0 * 0.1 + 4.0 * (hal::toSeconds(rig.clock.now()) - 0.1);
  EXPECT_GT(rig.base.wheelPositions()[0], 0.0);
  EXPECT_LT(rig.base.wheelPositions()[0], turned);
  for (int i = 0; i < 100; ++i) state = rig.cycle(-2.0);
  EXPECT_NEAR(state.wheel_velocity[0], -2.0, 1e-3);
  EXPECT_EQ(rig.base.counters().queue_full + rig.base.counters().send_errors, 0u);
}

TEST(Cia402Base, CyclicSynchronousVelocityFollowsEachSync) {
  hal::Cia402BaseSettings settings;
  settings.mode = co::kModeCyclicSynchronousVelocity;
  BaseRig rig(settings);
  bringUp(rig);
  for (int w = 0; w < 4; ++w) EXPECT_EQ(rig.drives.modeDisplay(w), co::kModeCyclicSynchronousVelocity);
  hal::BaseState state;
  for (int i = 0; i < 5; ++i) state = rig.cycle(3.0);
  EXPECT_EQ(state.faults, 0u);
  EXPECT_NEAR(rig.drives.commandedSpeed(2), 3.0, 1e-3) << "csv takes the target at the SYNC, no ramp";
  EXPECT_NEAR(state.wheel_velocity[2], 3.0, 1e-3);
}

TEST(Cia402Base, WriteIsHeldToTheCycleTheBusLoadWasComputedFor) {
  BaseRig rig;
  bringUp(rig);
  (void)rig.cycle(1.0);
  const auto sent = rig.base.counters().frames_sent;
  hal::BaseCommand command;
  for (int i = 0; i < 3; ++i) {
    rig.clock.sleepUntil(rig.clock.now() + hal::kMillisecond);
    EXPECT_EQ(rig.base.write(command), Status::kOk);
  }
  EXPECT_EQ(rig.base.counters().cycles_skipped, 3u);
  EXPECT_LE(rig.base.counters().frames_sent, sent + 1) << "at most a heartbeat";
}

/// Each fault: injected while driving at 5 rad/s; the time until the driver reports it (its
/// quick stops went out with the latch) and until every wheel is stopped.
struct FaultTiming {
  double report_ms = -1.0;
  double stopped_ms = -1.0;
};

FaultTiming timeFault(BaseRig& rig) {
  FaultTiming t;
  const hal::Nanoseconds start = rig.clock.now();
  for (int i = 0; i < 400; ++i) {  // 2 s
    const hal::BaseState state = rig.cycle(5.0);
    const double ms = hal::toSeconds(rig.clock.now() - start) * 1e3;
    if (t.report_ms < 0 && state.faults != 0) t.report_ms = ms;
    bool stopped = true;
    for (int w = 0; w < 4; ++w) stopped = stopped && std::abs(rig.wheels.speeds()[std::size_t(w)]) < 1e-6;
    if (t.report_ms >= 0 && stopped) {
      t.stopped_ms = ms;
      break;
    }
  }
  return t;
}

void driveAtSpeed(BaseRig& rig) {
  bringUp(rig);
  for (int i = 0; i < 40; ++i) (void)rig.cycle(5.0);
}

TEST(Cia402BaseFaults, AnEmcyQuickStopsEveryDrive) {
  BaseRig rig;
  driveAtSpeed(rig);
  rig.drives.raiseFault(1, 0x2310);  // continuous over-current
  const FaultTiming t = timeFault(rig);
  std::printf("EMCY: reported after %.0f ms, every wheel stopped after %.0f ms\n", t.report_ms, t.stopped_ms);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kEmergency);
  EXPECT_EQ(rig.base.faultWheel(), 1);
  EXPECT_EQ(rig.base.drive(1).emcy_code, 0x2310);
  hal::BaseState state;
  (void)rig.base.read(state);
  EXPECT_EQ(state.drive_error, 0x2310) << "the code reaches the HAL state, and from there the telemetry";
  EXPECT_NE(rig.base.drive(1).emcy_register, 0);
  EXPECT_GE(t.report_ms, 0.0);
  EXPECT_LE(t.report_ms, 10.0);
  EXPECT_GE(t.stopped_ms, 0.0) << "the other wheels ramp down at the quick-stop deceleration";
  EXPECT_LE(t.stopped_ms, 5.0 / 80.0 * 1e3 + 20.0);
}

TEST(Cia402BaseFaults, ASilentDriveFaultsWithinTheStaleTimeout) {
  BaseRig rig;
  driveAtSpeed(rig);
  rig.drives.silence(3, true);
  const FaultTiming t = timeFault(rig);
  std::printf("silent node: reported after %.0f ms (%s)\n", t.report_ms, hal::toString(rig.base.fault()));
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kStaleFeedback);
  EXPECT_EQ(rig.base.faultWheel(), 3);
  EXPECT_GE(t.report_ms, 50.0);
  EXPECT_LE(t.report_ms, 60.0);
}

TEST(Cia402BaseFaults, DroppedOrLateTpdosFaultAsStale) {
  {
    BaseRig rig;
    driveAtSpeed(rig);
    rig.drives.dropTpdos(0, 40);  // TPDO1 and TPDO2 for 100 ms
    EXPECT_GE(cyclesUntilFault(rig, 100, 5.0), 50.0);
    EXPECT_EQ(rig.base.fault(), hal::BaseFault::kStaleFeedback);
  }
  {
    BaseRig rig;
    driveAtSpeed(rig);
    rig.drives.dropTpdos(0, 10);  // 25 ms: inside the stale timeout, no fault
    EXPECT_LT(cyclesUntilFault(rig, 60, 5.0), 0.0);
  }
  {
    BaseRig rig;
    driveAtSpeed(rig);
    rig.drives.delayTpdos(2, 80 * hal::kMillisecond);
    EXPECT_GE(cyclesUntilFault(rig, 100, 5.0), 50.0);
    EXPECT_EQ(rig.base.fault(), hal::BaseFault::kStaleFeedback);
  }
}

TEST(Cia402BaseFaults, BusOffAndErrorPassiveFaultAtOnce) {
  {
    BaseRig rig;
    driveAtSpeed(rig);
    rig.bus.setBusOff(true);
    EXPECT_LE(cyclesUntilFault(rig, 10, 5.0), 5.0);
    EXPECT_EQ(rig.base.fault(), hal::BaseFault::kBusOff);
  }
  {
    BaseRig rig;
    driveAtSpeed(rig);
    rig.bus.setErrorPassive(true);
    EXPECT_LE(cyclesUntilFault(rig, 10, 5.0), 5.0);
    EXPECT_EQ(rig.base.fault(), hal::BaseFault::kErrorPassive);
  }
}

TEST(Cia402BaseFaults, AFullTransmitQueueIsCountedAndNoStaleCommandFollowsTheFault) {
  BaseRig rig;
  driveAtSpeed(rig);
  rig.bus.endpoint(1).setTransmitQueueFull(true);
  // The drives hear nothing from the controller: after the consumer time they quick-stop
  // themselves and say why with an EMCY (0x8130, heartbeat), which the driver reports.
  const double ms = cyclesUntilFault(rig, 100, 5.0);
  std::printf("transmit queue full: the drives stopped themselves, reported after %.0f ms\n", ms);
  EXPECT_GT(rig.base.counters().queue_full, 0u);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kEmergency);
  EXPECT_EQ(rig.base.drive(0).emcy_code, 0x8130);
  // The consumer time (100 ms) counts from the last heartbeat, up to 20 ms before the queue filled.
  EXPECT_GE(ms, 75.0);
  EXPECT_LE(ms, 130.0);
  EXPECT_TRUE(rig.allDrives(co::PowerState::kQuickStopActive) || rig.allDrives(co::PowerState::kSwitchOnDisabled));
  // When the queue drains, only quick stops go out.
  rig.bus.endpoint(1).setTransmitQueueFull(false);
  for (int i = 0; i < 20; ++i) (void)rig.cycle(5.0);
  for (int w = 0; w < 4; ++w) EXPECT_EQ(rig.drives.commandedSpeed(w), 0.0);
}

TEST(Cia402BaseFaults, ADeadControllerStopsTheDrivesByTheirHeartbeatConsumer) {
  BaseRig rig;
  driveAtSpeed(rig);
  // The controller stops: no read, no write, no heartbeat. Only the drives run on.
  hal::Nanoseconds stopped_at = -1;
  for (int ms = 1; ms <= 500 && stopped_at < 0; ++ms) {
    rig.step();
    if (rig.allDrives(co::PowerState::kQuickStopActive) || rig.allDrives(co::PowerState::kSwitchOnDisabled)) {
      stopped_at = ms;
    }
  }
  std::printf("dead controller: every drive in quick stop after %lld ms\n", static_cast<long long>(stopped_at));
  EXPECT_GE(stopped_at, 100 - 20);  // the consumer time, counted from the last heartbeat
  EXPECT_LE(stopped_at, 130);
}

TEST(Cia402BaseFaults, RecoveryIsADeliberateFaultResetAndReEnable) {
  BaseRig rig;
  driveAtSpeed(rig);
  rig.drives.raiseFault(2, 0x4310);  // over-temperature
  (void)cyclesUntilFault(rig, 10, 5.0);
  ASSERT_EQ(rig.base.fault(), hal::BaseFault::kEmergency);
  for (int i = 0; i < 40; ++i) (void)rig.cycle(5.0);
  EXPECT_EQ(rig.drives.powerState(2), co::PowerState::kFault) << "nothing resets it on its own";
  ASSERT_EQ(rig.base.recover(), Status::kOk) << rig.base.error();
  EXPECT_TRUE(rig.allDrives(co::PowerState::kOperationEnabled));
  hal::BaseState state;
  for (int i = 0; i < 40; ++i) state = rig.cycle(2.0);
  EXPECT_EQ(state.faults, 0u);
  EXPECT_NEAR(state.wheel_velocity[2], 2.0, 0.05);
}

TEST(Cia402BaseBringUp, AnSdoAbortNamesNodeObjectAndCode) {
  BaseRig rig;
  rig.drives.abortSdo(1, co::od::kModesOfOperation, co::sdo::kInvalidValue);
  EXPECT_EQ(rig.base.configure(), Status::kError);
  const std::string error = rig.base.error();
  EXPECT_TRUE(contains(error, "base: configure: node 2: write the mode of operation (0x6060:0): SDO abort 0x06090030 "
                              "(invalid value for parameter)"))
      << error;
}

TEST(Cia402BaseBringUp, ADriveThatStopsAnsweringMidwayTimesOut) {
  BaseRig rig;
  rig.drives.stopAnsweringSdoAfter(3, 6);
  EXPECT_EQ(rig.base.configure(), Status::kError);
  EXPECT_TRUE(contains(rig.base.error(), "node 4: ")) << rig.base.error();
  EXPECT_TRUE(contains(rig.base.error(), "no SDO response within 100 ms")) << rig.base.error();
}

TEST(Cia402BaseBringUp, ADeadNodeNeverBootsAndIsNamed) {
  BaseRig rig;
  rig.drives.silence(2, true);
  EXPECT_EQ(rig.base.configure(), Status::kError);
  EXPECT_TRUE(contains(rig.base.error(), "base: boot-up: node 3: no boot-up frame within 2000 ms")) << rig.base.error();
}

TEST(Cia402BaseBringUp, ADriveInFaultIsResetOnARisingEdge) {
  BaseRig rig;
  ASSERT_EQ(rig.base.configure(), Status::kOk) << rig.base.error();
  rig.drives.raiseFault(0, 0x5530);
  ASSERT_EQ(rig.base.activate(), Status::kOk) << rig.base.error();
  EXPECT_TRUE(rig.allDrives(co::PowerState::kOperationEnabled));
}

TEST(Cia402Base, MalformedAndForeignFramesAreCountedAndNeverApplied) {
  BaseRig rig;
  bringUp(rig);
  for (int i = 0; i < 10; ++i) (void)rig.cycle(2.0);
  can::Transport& intruder = rig.bus.endpoint(2);  // a third node on the bus
  const auto malformed = rig.base.counters().malformed;
  const auto unexpected = rig.base.counters().unexpected;
  // Node 1's TPDO1 cut to 3 bytes, saying "fault"; its heartbeat with 2 bytes, saying "stopped";
  // an EMCY of 4 bytes; an SDO response nobody asked for; a COB-ID nobody uses.
  can::Frame tpdo = co::tpdo1(1, 0x0008, 999999);
  tpdo.dlc = 3;
  can::Frame heartbeat = co::heartbeat(1, co::NmtState::kStopped);
  heartbeat.dlc = 2;
  can::Frame emcy = co::emcy(1, 0x2310, 1);
  emcy.dlc = 4;
  const can::Frame sdo = co::sdoResponse(2, co::Sdo{co::SdoKind::kAbort, 0x6060, 0, co::sdo::kGeneralError, 4});
  can::Frame foreign;
  foreign.id = 0x123;
  foreign.dlc = 8;
  for (const can::Frame& f : {tpdo, heartbeat, emcy, sdo, foreign}) ASSERT_EQ(intruder.send(f), can::SendResult::kOk);
  hal::BaseState state;
  for (int i = 0; i < 10; ++i) state = rig.cycle(2.0);
  EXPECT_EQ(rig.base.counters().malformed - malformed, 3u);
  EXPECT_EQ(rig.base.counters().unexpected - unexpected, 2u);
  EXPECT_EQ(state.faults, 0u) << hal::toString(rig.base.fault());
  EXPECT_NEAR(state.wheel_velocity[0], 2.0, 0.05) << "the cut TPDO's velocity was not taken";
  EXPECT_EQ(rig.base.drive(0).emcy_code, 0) << "the short EMCY was not taken";
}

TEST(Cia402Base, ReadAndWriteAllocateNothing) {
  BaseRig rig;
  bringUp(rig);
  std::size_t allocations = 0;
  {
    AllocationGuard guard;
    for (int i = 0; i < 2000; ++i) (void)rig.cycle(i % 2 ? 3.0 : -3.0);
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(rig.base.fault(), hal::BaseFault::kNone);
}

}  // namespace
}  // namespace teleloco::test
