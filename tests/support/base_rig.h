#pragma once
/// @file base_rig.h
/// The CiA 402 base driver's bench: four emulated drives and the driver on the in-memory CAN
/// bus, in lockstep — the driver's waits sleep on a SimClock whose every millisecond steps the
/// drives. Shared by the driver's tests and its benchmark.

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

struct BaseRig : sim::Stepper {
  explicit BaseRig(hal::Cia402BaseSettings settings = {})
      : cycle_period(settings.cycle),
        drives(bus.endpoint(0), wheels),
        clock(*this),
        base(std::move(settings), bus.endpoint(1), clock) {}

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
  sim::MemoryCanBus bus;
  sim::IdealWheels wheels;
  sim::Cia402Drives drives;
  sim::SimClock clock;
  hal::Cia402Base base;
};

}  // namespace teleloco::test
