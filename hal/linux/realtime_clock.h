#pragma once
/// @file realtime_clock.h
/// The real-time backend of hal::Clock: CLOCK_MONOTONIC, absolute-deadline sleeps
/// (clock_nanosleep with TIMER_ABSTIME), so a late tick never shifts the ones after it.

#include "hal/clock.h"

namespace teleloco::hal {

class RealTimeClock final : public Clock {
 public:
  Nanoseconds now() const override;
  void sleepUntil(Nanoseconds deadline) override;
};

/// CLOCK_MONOTONIC now [ns]: for execution-time counters, in simulation too (they measure the
/// computer, not the simulated world, and never enter the log).
Nanoseconds monotonicNow();

}  // namespace teleloco::hal
