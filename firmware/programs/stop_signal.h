#pragma once
/// @file stop_signal.h
/// SIGINT and SIGTERM end a deployed program cleanly: the handler only sets a flag, which the
/// loop reads between ticks (as the executive's finished()); the program then brings its devices
/// to their safe outputs, flushes its files and exits 0.

#include <atomic>

#include "firmware/teleop/robot_system.h"
#include "hal/clock.h"

namespace teleloco::programs {

/// Installs the handlers (sigaction, no SA_RESTART: a blocking call returns EINTR).
void installStopSignals();
/// True once SIGINT or SIGTERM arrived.
bool stopRequested();
/// The signal that arrived (0: none), for the exit message.
int stopSignal();

/// SIGUSR1: a fault to inject (the world raises an EMCY on its first drive). Installed by
/// installStopSignals(); takeFaultRequest() returns true once per signal.
bool takeFaultRequest();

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
