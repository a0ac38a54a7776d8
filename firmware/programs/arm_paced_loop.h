#pragma once
/// @file arm_paced_loop.h
/// The deployed loop of a side that drives a torque-controlled arm: paced by the arm's stream, as
/// the vendor's library runs its control loop. Each tick starts when the arm's next state is in —
/// a new, valid state from the arm's own address (hal::UdpArm::waitForState): a wake-up that
/// brings none (a duplicate, junk, a foreign datagram, a socket error) starts nothing, so no
/// controller advances faster than the arm — and the answer leaves at once and reaches the arm
/// within its cycle, whatever the phase between the two computers' clocks; if no state comes
/// within 1.5 periods the tick runs anyway (the supervisor then judges the state stale). A loop on its own deadlines would answer at a fixed
/// but arbitrary phase instead, and near the arm's cycle boundary lose commands to jitter — which
/// the hardware-in-the-loop runs showed (docs/hil.md). Its wake-up latency is the time from the
/// state's arrival at the socket (the kernel's stamp) to the start of the tick that answers it.

#include <cmath>
#include <cstdint>

#include "hal/linux/socket.h"
#include "hal/linux/udp_arm.h"

namespace teleloco::programs {

struct PacedRun {
  std::uint64_t ticks = 0;
  std::uint64_t unpaced = 0;  ///< ticks that ran without a fresh state after 1.5 periods
};

/// Runs executive.tick() until finished() is true, and gives executive.recordWake() each fresh
/// state's latency (in program time, as the executive's other times). time_scale: the programs'
/// common scale (the wait is a real-time poll of 1.5 periods of program time). between() runs
/// after each tick, before the wait (the robot's recoveries: slow work, outside the tick).
template <class Executive, class Finished, class Between>
PacedRun runPacedByArm(Executive& executive, hal::UdpArm& arm, double time_scale, Finished finished,
                       Between between) {
  const auto wait = static_cast<hal::Nanoseconds>(std::llround(1.5e6 / time_scale));
  PacedRun run;
  hal::Nanoseconds answered = 0;  // the arrival stamp of the newest state answered
  while (!finished()) {
    const hal::Nanoseconds tick_start = net::realtimeNow();  // the arrival stamps' clock
    executive.tick();
    ++run.ticks;
    const hal::Nanoseconds arrival = arm.newestArrivalRealtime();
    if (arrival != 0 && arrival != answered) {
      executive.recordWake(static_cast<hal::Nanoseconds>(std::llround(double(tick_start - arrival) * time_scale)));
      answered = arrival;
    }
    between();
    if (!arm.waitForState(wait)) ++run.unpaced;
  }
  return run;
}

template <class Executive, class Finished>
PacedRun runPacedByArm(Executive& executive, hal::UdpArm& arm, double time_scale, Finished finished) {
  return runPacedByArm(executive, arm, time_scale, finished, [] {});
}

}  // namespace teleloco::programs
