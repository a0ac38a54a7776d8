#pragma once
/// @file base_rig.h
/// The CiA 402 base driver's bench: four emulated drives and the driver on one CAN bus, in
/// lockstep — the driver's waits sleep on a SimClock whose every millisecond steps the drives.
/// The bus is a parameter: the in-memory one (BaseRig), or two UDP ends on loopback
/// (tests/support/udp_can_rig.h). Shared by the driver's tests and its benchmark.

#include "hal/linux/cia402_base.h"
#include "sim_hal/devices/cia402_drives.h"
#include "sim_hal/devices/memory_can_bus.h"
#include "sim_hal/devices/sim_clock.h"

namespace teleloco::test {

/// One base cycle on any clock: wait a period, read, command `speed` on every wheel.
inline hal::BaseState baseCycle(hal::Cia402Base& base, hal::Clock& clock, hal::Nanoseconds period, double speed) {
  clock.sleepUntil(clock.now() + period);
  hal::BaseState state;
  (void)base.read(state);
  hal::BaseCommand command;
  command.wheel_velocity.fill(speed);
  (void)base.write(command);
  return state;
}

/// The in-memory bus as the rig's: endpoint 0 is the drives', 1 the driver's, 2 and 3 are free
/// (a third node, an intruder). Every frame is delivered when it is sent.
struct MemoryRigBus : sim::MemoryCanBus {
  can::Transport& drivesEnd() { return endpoint(0); }
  can::Transport& baseEnd() { return endpoint(1); }
};

/// Bus: default-constructible, owns the two ends, drivesEnd() and baseEnd(). The lockstep needs
/// a frame sent by one side to be there when the other side next reads; a bus that does not
/// deliver at once (UDP) makes its ends' receive() wait for what is in flight, bounded.
template <class Bus>
struct BasicBaseRig : sim::Stepper {
  explicit BasicBaseRig(hal::Cia402BaseSettings settings = {})
      : cycle_period(settings.cycle),
        drives(bus.drivesEnd(), wheels),
        clock(*this),
        base(std::move(settings), bus.baseEnd(), clock) {}

  hal::Nanoseconds stepSize() const override { return hal::kMillisecond; }
  void step() override {
    now += hal::kMillisecond;
    drives.step(now);
  }

  /// configure + activate; false with base.error() set.
  bool bringUp() {
    return base.configure() == hal::Status::kOk && base.activate() == hal::Status::kOk;
  }
  hal::BaseState cycle(double speed) { return baseCycle(base, clock, cycle_period, speed); }
  bool allDrives(canopen::PowerState state) const {
    for (int w = 0; w < 4; ++w) {
      if (drives.powerState(w) != state) return false;
    }
    return true;
  }

  hal::Nanoseconds cycle_period;
  hal::Nanoseconds now = 0;
  Bus bus;
  sim::IdealWheels wheels;
  sim::Cia402Drives drives;
  sim::SimClock clock;
  hal::Cia402Base base;
};

using BaseRig = BasicBaseRig<MemoryRigBus>;

}  // namespace teleloco::test
