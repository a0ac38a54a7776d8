// The CiA 402 base driver over the kernel's SocketCAN on vcan0 against the four emulated drives
// on their own socket, as on a real bus: bring-up, driving, and every injected fault into the
// safe state, with the frames printed as candump prints them. Runs in the qemu guest (label
// hil): its time is unreliable, so the timeouts are loose and only function is checked.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include "hal/linux/cia402_base.h"
#include "hal/linux/realtime_clock.h"
#include "hal/linux/socketcan.h"
#include "sim_hal/devices/cia402_drives.h"
#include "tests/support/base_rig.h"

namespace teleloco::test {
namespace {

namespace co = canopen;
using hal::Status;

constexpr const char* kInterface = "vcan0";

/// candump's default line: "  vcan0  602   [8]  2F 60 60 00 03 00 00 00".
void printCandump(const can::Frame& f) {
  std::printf("  %s  %03X   [%u] ", kInterface, f.id, f.dlc);
  for (int i = 0; i < f.dlc; ++i) std::printf(" %02X", f.data[std::size_t(i)]);
  std::printf("\n");
}

/// The drives in their own thread on their own socket, stepped every millisecond of real time;
/// fault injection goes through run(), under the lock the thread steps with.
class DrivesOnVcan {
 public:
  DrivesOnVcan() : transport_(kInterface), drives_(transport_, wheels_) {
    thread_ = std::thread([this] {
      hal::RealTimeClock clock;
      hal::Nanoseconds next = clock.now();
      while (!stop_) {
        next += hal::kMillisecond;
        clock.sleepUntil(next);
        std::lock_guard<std::mutex> lock(mutex_);
        drives_.step(clock.now());
      }
    });
  }
  ~DrivesOnVcan() {
    stop_ = true;
    thread_.join();
  }
  template <class F>
  auto run(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(drives_, wheels_);
  }

 private:
  can::SocketCanTransport transport_;
  sim::IdealWheels wheels_;
  sim::Cia402Drives drives_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

bool vcanAvailable() {
  try {
    can::SocketCanTransport probe(kInterface);
    return true;
  } catch (const std::exception& e) {
    std::printf("no %s here (%s)\n", kInterface, e.what());
    return false;
  }
}

/// Loose timing for the emulated guest (stalls of 20–30 ms are normal there).
hal::Cia402BaseSettings guestSettings() {
  hal::Cia402BaseSettings s;
  s.cycle = 10 * hal::kMillisecond;
  s.drive_heartbeat = 100 * hal::kMillisecond;
  s.controller_heartbeat = 50 * hal::kMillisecond;
  s.consumer_time = 500 * hal::kMillisecond;
  s.heartbeat_timeout = 600 * hal::kMillisecond;
  s.stale_timeout = 300 * hal::kMillisecond;
  s.sdo_timeout = 500 * hal::kMillisecond;
  s.state_timeout = 2 * hal::kSecond;
  s.boot_timeout = 3 * hal::kSecond;
  return s;
}

struct Controller {
  can::SocketCanTransport transport{kInterface};
  hal::RealTimeClock clock;
  hal::Cia402Base base{guestSettings(), transport, clock};

  hal::BaseState cycle(double speed) { return baseCycle(base, clock, guestSettings().cycle, speed); }
  /// Cycles (bounded) until a fault; true if one came.
  bool untilFault(int cycles, double speed) {
    for (int i = 0; i < cycles; ++i) {
      if (cycle(speed).faults != 0) return true;
    }
    return false;
  }
};

class Cia402BaseOnVcan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (vcanAvailable()) return;
    // The guest (guest.sh sets HIL_GUEST) exists to have vcan0: there its absence fails.
    if (std::getenv("HIL_GUEST") != nullptr) FAIL() << "in the HIL guest without " << kInterface;
    GTEST_SKIP() << "needs " << kInterface << " (ctest -L hil in the guest, or docs/hil.md)";
  }
};

TEST_F(Cia402BaseOnVcan, BringsUpDrivesAndPrintsTheBusAsCandumpWould) {
  can::SocketCanTransport monitor(kInterface);
  DrivesOnVcan drives;
  Controller controller;
  ASSERT_EQ(controller.base.configure(), Status::kOk) << controller.base.error();
  ASSERT_EQ(controller.base.activate(), Status::kOk) << controller.base.error();
  hal::BaseState state;
  for (int i = 0; i < 100; ++i) state = controller.cycle(3.0);
  EXPECT_EQ(state.faults, 0u) << hal::toString(controller.base.fault());
  EXPECT_NEAR(state.wheel_velocity[0], 3.0, 0.05);
  EXPECT_TRUE(drives.run([](sim::Cia402Drives& d, sim::IdealWheels&) {
    return d.powerState(3) == co::PowerState::kOperationEnabled;
  }));
  // The first frames of the bring-up and the last of the cycle, as candump shows them.
  can::Frame frame;
  int shown = 0, total = 0;
  std::printf("candump %s (first 24 frames):\n", kInterface);
  while (monitor.receive(frame) && total < 100000) {
    if (shown++ < 24) printCandump(frame);
    ++total;
  }
  std::printf("... %d frames in all\n", total);
  EXPECT_GT(total, 200);
}

TEST_F(Cia402BaseOnVcan, SurvivesEveryInjectedFaultIntoTheSafeState) {
  struct Fault {
    const char* name;
    void (*inject)(sim::Cia402Drives&);
    hal::BaseFault expected;
  };
  const Fault faults[] = {
      {"EMCY", [](sim::Cia402Drives& d) { d.raiseFault(1, 0x2310); }, hal::BaseFault::kEmergency},
      {"silent node", [](sim::Cia402Drives& d) { d.silence(2, true); }, hal::BaseFault::kStaleFeedback},
      {"dropped TPDOs", [](sim::Cia402Drives& d) { d.dropTpdos(0, 1000); }, hal::BaseFault::kStaleFeedback},
      {"late TPDOs", [](sim::Cia402Drives& d) { d.delayTpdos(3, hal::kSecond); }, hal::BaseFault::kStaleFeedback},
  };
  for (const Fault& f : faults) {
    DrivesOnVcan drives;
    Controller controller;
    ASSERT_EQ(controller.base.configure(), Status::kOk) << f.name << ": " << controller.base.error();
    ASSERT_EQ(controller.base.activate(), Status::kOk) << f.name << ": " << controller.base.error();
    for (int i = 0; i < 30; ++i) (void)controller.cycle(4.0);
    drives.run([&](sim::Cia402Drives& d, sim::IdealWheels&) {
      f.inject(d);
      return 0;
    });
    EXPECT_TRUE(controller.untilFault(300, 4.0)) << f.name;
    EXPECT_EQ(controller.base.fault(), f.expected) << f.name << ": " << hal::toString(controller.base.fault());
    // The safe state: every wheel that still listens has stopped (bounded wait, loose time).
    bool stopped = false;
    for (int i = 0; i < 300 && !stopped; ++i) {
      (void)controller.cycle(4.0);
      stopped = drives.run([](sim::Cia402Drives& d, sim::IdealWheels&) {
        for (int w = 0; w < 4; ++w) {
          if (std::abs(d.commandedSpeed(w)) > 1e-9 && d.nmtState(w) == co::NmtState::kOperational) return false;
        }
        return true;
      });
    }
    EXPECT_TRUE(stopped) << f.name << ": a wheel still turns";
    std::printf("%s: %s, every wheel stopped\n", f.name, hal::toString(controller.base.fault()));
  }
}

TEST_F(Cia402BaseOnVcan, BringUpFaultsNameTheNodeAndTheStep) {
  {
    DrivesOnVcan drives;
    drives.run([](sim::Cia402Drives& d, sim::IdealWheels&) {
      d.abortSdo(2, co::od::kQuickStopOption, co::sdo::kInvalidValue);
      return 0;
    });
    Controller controller;
    EXPECT_EQ(controller.base.configure(), Status::kError);
    EXPECT_NE(std::string(controller.base.error()).find("node 3: write the quick stop option (0x605A:0): SDO abort "
                                                        "0x06090030"),
              std::string::npos)
        << controller.base.error();
  }
  {
    DrivesOnVcan drives;
    drives.run([](sim::Cia402Drives& d, sim::IdealWheels&) {
      d.stopAnsweringSdoAfter(0, 10);
      return 0;
    });
    Controller controller;
    EXPECT_EQ(controller.base.configure(), Status::kError);
    EXPECT_NE(std::string(controller.base.error()).find("node 1: "), std::string::npos) << controller.base.error();
    EXPECT_NE(std::string(controller.base.error()).find("no SDO response"), std::string::npos) << controller.base.error();
  }
}

TEST_F(Cia402BaseOnVcan, ADeadControllerIsStoppedByTheDrivesThemselves) {
  DrivesOnVcan drives;
  {
    Controller controller;
    ASSERT_EQ(controller.base.configure(), Status::kOk) << controller.base.error();
    ASSERT_EQ(controller.base.activate(), Status::kOk) << controller.base.error();
    for (int i = 0; i < 30; ++i) (void)controller.cycle(4.0);
  }  // the controller's process is gone: no heartbeat any more
  hal::RealTimeClock clock;
  bool stopped = false;
  for (int i = 0; i < 300 && !stopped; ++i) {  // ≤ 3 s
    clock.sleepUntil(clock.now() + 10 * hal::kMillisecond);
    stopped = drives.run([](sim::Cia402Drives& d, sim::IdealWheels&) {
      for (int w = 0; w < 4; ++w) {
        if (d.powerState(w) == co::PowerState::kOperationEnabled) return false;
      }
      return true;
    });
  }
  EXPECT_TRUE(stopped) << "a drive still runs without its controller";
}

}  // namespace
}  // namespace teleloco::test
