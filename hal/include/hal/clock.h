#pragma once
/// @file clock.h
/// The only source of time for the executive (libfranka Duration, ros2_control read/update/write
/// with time and period). Two backends: the real-time clock (absolute-deadline sleep on
/// CLOCK_MONOTONIC, hal/linux) and the simulator's lockstep clock (sim_hal/devices), whose
/// sleepUntil steps the physics — in simulation nothing else moves time.

#include "hal/time.h"

namespace teleloco::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  /// The current time [ns] on this clock's monotonic time line.
  virtual Nanoseconds now() const = 0;
  /// Returns once now() ≥ deadline (at once if it already is).
  virtual void sleepUntil(Nanoseconds deadline) = 0;
  /// This clock's time of a CLOCK_MONOTONIC instant [ns], for stamps the kernel takes (input
  /// events). A clock whose time line is the computer's maps it (hal::ScaledClock); the default
  /// is CLOCK_MONOTONIC itself. A simulated clock has no kernel stamps to map.
  virtual Nanoseconds fromMonotonic(Nanoseconds t) const { return t; }
};

}  // namespace teleloco::hal
