#pragma once
/// @file paced_clock.h
/// The lockstep clock paced to the wall clock: sleepUntil(t) first steps the simulation to t,
/// then sleeps on a real-time clock until the same offset from the start has passed. The
/// executive then runs at 1 kHz of wall time exactly as on the robot (absolute-deadline
/// sleeps), while the simulated world still moves only in lockstep — useful for watching a run
/// live or for a hardware-in-the-loop peer that needs real time.

#include "hal/clock.h"

namespace teleloco::sim {

class PacedClock final : public hal::Clock {
 public:
  /// simulation: the lockstep clock; wall: the real-time clock to pace against.
  PacedClock(hal::Clock& simulation, hal::Clock& wall)
      : simulation_(simulation), wall_(wall), wall_origin_(wall.now() - simulation.now()) {}

  /// Restarts the pacing from now (call when the loop starts, after the slow start-up).
  void anchor() { wall_origin_ = wall_.now() - simulation_.now(); }

  hal::Nanoseconds now() const override { return simulation_.now(); }
  void sleepUntil(hal::Nanoseconds deadline) override {
    simulation_.sleepUntil(deadline);
    wall_.sleepUntil(wall_origin_ + deadline);
    wall_lateness_ = wall_.now() - (wall_origin_ + deadline);
  }
  /// How late the last wake-up was on the wall clock (now() cannot tell: it is the simulation's).
  hal::Nanoseconds wallLateness() const { return wall_lateness_; }

 private:
  hal::Clock& simulation_;
  hal::Clock& wall_;
  hal::Nanoseconds wall_origin_;
  hal::Nanoseconds wall_lateness_ = 0;
};

}  // namespace teleloco::sim
