#pragma once
/// @file sim_clock.h
/// The lockstep clock (ArduPilot wait_clock, PX4 LockstepScheduler): sleepUntil(t) steps the
/// simulation until its time reaches t. The simulation is the only thing that moves time, so a
/// run is faster than real time and bit-identical for the same inputs.

#include "hal/clock.h"

namespace teleloco::sim {

/// Something that advances simulated time in fixed steps.
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual hal::Nanoseconds stepSize() const = 0;
  virtual void step() = 0;
};

class SimClock final : public hal::Clock {
 public:
  explicit SimClock(Stepper& stepper) : stepper_(stepper), step_(stepper.stepSize()) {}
  hal::Nanoseconds now() const override { return now_; }
  void sleepUntil(hal::Nanoseconds deadline) override {
    while (now_ < deadline) {  // bounded: (deadline − now) / step iterations
      stepper_.step();
      now_ += step_;
    }
  }

 private:
  Stepper& stepper_;
  hal::Nanoseconds step_;
  hal::Nanoseconds now_ = 0;
};

}  // namespace teleloco::sim
