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

/// CLOCK_MONOTONIC slowed down by a time scale in (0, 1], from an origin taken at construction:
/// now() = (monotonic − origin) · scale. The deployed programs run on it in an emulated guest that
/// cannot keep 1 kHz (docs/hil.md): with the same scale in all of them, a millisecond of each
/// program's time is the same stretch of real time, and a host stall shrinks by the scale.
class ScaledClock final : public Clock {
 public:
  /// Throws std::invalid_argument unless 0 < scale ≤ 1.
  explicit ScaledClock(double scale);
  Nanoseconds now() const override;
  void sleepUntil(Nanoseconds deadline) override;
  Nanoseconds fromMonotonic(Nanoseconds t) const override;
  double scale() const { return scale_; }

 private:
  double scale_;
  Nanoseconds origin_;
};

/// CLOCK_MONOTONIC now [ns]: for execution-time counters, in simulation too (they measure the
/// computer, not the simulated world, and never enter the log).
Nanoseconds monotonicNow();

}  // namespace teleloco::hal
