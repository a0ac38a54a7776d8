// The CiA 402 base driver's per-cycle cost — read (drain 8 TPDOs and heartbeats, supervise) and
// write (4 RPDOs, the heartbeat) — on the in-memory bus, with the emulated drives stepped
// between cycles (untimed), and the bus load of the configurations the driver accepts or refuses.

#include <cstdio>

#include "tests/bench/latency_stats.h"
#include "tests/support/base_rig.h"

namespace teleloco::bench {
namespace {

void baseCycle(benchmark::State& state, std::int8_t mode, const char* label) {
  hal::Cia402BaseSettings settings;
  settings.mode = mode;
  test::BaseRig rig(settings);
  if (!rig.bringUp()) {
    state.SkipWithError(rig.base.error());
    return;
  }
  hal::BaseState base_state;
  hal::BaseCommand command;
  command.wheel_velocity.fill(3.0);
  timeEachCall(
      state, label, [&] { rig.clock.sleepUntil(rig.clock.now() + settings.cycle); },
      [&] {
        (void)rig.base.read(base_state);
        (void)rig.base.write(command);
      });
  if (rig.base.fault() != hal::BaseFault::kNone) state.SkipWithError(hal::toString(rig.base.fault()));
  // Every timed call did the whole exchange: frames in and out, no cycle skipped.
  state.counters["frames_in_per_cycle"] = double(rig.base.counters().frames_received) / double(state.iterations());
  state.counters["cycles_skipped"] = double(rig.base.counters().cycles_skipped);
}

void profileVelocity(benchmark::State& state) {
  baseCycle(state, canopen::kModeProfileVelocity, "Cia402Base read + write (pv)");
}
void cyclicSynchronous(benchmark::State& state) {
  baseCycle(state, canopen::kModeCyclicSynchronousVelocity, "Cia402Base read + write (csv)");
}
BENCHMARK(profileVelocity)->Iterations(20000)->Unit(benchmark::kMicrosecond);
BENCHMARK(cyclicSynchronous)->Iterations(20000)->Unit(benchmark::kMicrosecond);

void printBusLoads() {
  std::printf("\nbase bus load at 1 Mbit/s (worst-case stuffing; refused above 60 %%):\n");
  for (const int hz : {100, 200, 250, 500, 1000}) {
    for (const std::int8_t mode : {canopen::kModeProfileVelocity, canopen::kModeCyclicSynchronousVelocity}) {
      hal::Cia402BaseSettings s;
      s.mode = mode;
      s.cycle = hal::kSecond / hz;
      std::printf("  %4d Hz %-4s %6.1f %%\n", hz, mode == canopen::kModeProfileVelocity ? "pv" : "csv",
                  100 * hal::busLoad(s));
    }
  }
}

}  // namespace
}  // namespace teleloco::bench

int main(int argc, char** argv) {
  const int status = teleloco::bench::runBenchmarks(argc, argv);
  teleloco::bench::printBusLoads();
  return status;
}
