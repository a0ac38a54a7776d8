#pragma once
/// @file stop_signal.h
/// SIGINT and SIGTERM end a deployed program cleanly: the handler only sets a flag, which the
/// loop reads between ticks (as the executive's finished()); the program then brings its devices
/// to their safe outputs, flushes its files and exits 0.

#include <atomic>

#include "firmware/teleop/robot_system.h"
#include "hal/clock.h"
#include "hal/keyboard.h"

namespace teleloco::programs {

/// Installs the handlers (sigaction, no SA_RESTART: a blocking call returns EINTR).
void installStopSignals();
/// True once SIGINT or SIGTERM arrived.
bool stopRequested();
/// The signal that arrived (0: none), for the exit message.
int stopSignal();

/// SIGUSR1: the world raises an EMCY on its first drive (a fault to inject); a station without
/// keys presses its engage key (a remote engage button, or a script's). Installed by
/// installStopSignals(); takeUserSignal() returns true once per signal.
bool takeUserSignal();

/// The engage key of a station without a keyboard (`keys: none`): held for kHeld of the
/// program's time after each SIGUSR1, none of the other keys ever.
class SignalEngageKey final : public hal::LifecycleDevice<hal::Keyboard> {
 public:
  static constexpr hal::Nanoseconds kHeld = 200 * hal::kMillisecond;  ///< past the keys' debounce
  explicit SignalEngageKey(const hal::Clock& clock) : clock_(clock) {}
  const char* name() const override { return "engage signal (SIGUSR1)"; }
  hal::Status read(hal::KeyState& state) override;

 private:
  const hal::Clock& clock_;
  hal::Nanoseconds until_ = -1;
};

/// The robot's end of the run: a signal, or the configured duration on the program's clock.
class StopCondition final : public exec::TruthSource {
 public:
  StopCondition(const hal::Clock& clock, double duration_seconds);
  void fill(exec::TelemetryRecord&) const override {}
  bool finished() const override;

 private:
  const hal::Clock& clock_;
  hal::Nanoseconds end_;  ///< 0: no duration
};

}  // namespace teleloco::programs
