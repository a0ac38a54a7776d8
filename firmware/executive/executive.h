#pragma once
/// @file executive.h
/// The cyclic executive: every base tick it runs the due tasks of a static frame table in
/// table order (read → … → write), measures each on the monotonic clock, then sleeps on the
/// injected hal::Clock until the next absolute deadline. With the simulator's lockstep clock the
/// sleep steps the physics; with the real-time clock it is an absolute-deadline sleep — the
/// same code either way. The tick itself allocates nothing and has no unbounded loop.

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "firmware/executive/frame_table.h"
#include "firmware/executive/latency_histogram.h"
#include "hal/clock.h"

namespace teleloco::exec {

/// The cyclic loop on absolute deadlines, for anything that has tick(), finished(), idle() and
/// woke(lateness): tick, stop once finished() or after max_ticks, idle() (not timed), sleep on the
/// injected clock to the next deadline, tell woke() how late the wake-up was. Returns the ticks
/// run; `late` counts ticks that ran past their slot (real time only). One loop for the executive
/// and for compositions of several (lockstep).
template <class Ticker>
std::uint64_t runOnDeadlines(hal::Clock& clock, hal::Nanoseconds period, std::uint64_t max_ticks, Ticker& ticker,
                             std::uint64_t& late) {
  hal::Nanoseconds deadline = clock.now();
  std::uint64_t ticks = 0;
  while (ticks < max_ticks) {
    ticker.tick();
    ++ticks;
    if (ticker.finished()) break;
    deadline += period;
    if (clock.now() > deadline) ++late;
    ticker.idle();
    clock.sleepUntil(deadline);
    ticker.woke(clock.now() - deadline);
  }
  return ticks;
}

/// What System must offer besides its tasks: finished() ends the run (checked after each tick),
/// idle() runs in the sleep phase between ticks (not timed, not part of the tick: e.g. the
/// simulation waits there for the log writer instead of dropping records).
template <class System, std::size_t N>
class Executive {
 public:
  using Table = std::array<FrameTask<System>, N>;
  /// A function returning the monotonic time of the computer [ns], for the counters only.
  using Stopwatch = hal::Nanoseconds (*)();

  Executive(hal::Clock& clock, System& system, const Table& table, hal::Nanoseconds period,
            Stopwatch stopwatch)
      : clock_(clock), system_(system), table_(table), period_(period), stopwatch_(stopwatch) {
    const int bad = validateTable(table_.data(), N);
    if (bad >= 0) {
      throw std::invalid_argument(std::string("frame table: task '") + table_[std::size_t(bad)].name +
                                  "' needs divider ≥ 1, 0 ≤ offset < divider, budget > 0");
    }
    if (period_ <= 0) throw std::invalid_argument("frame table: the base tick must be > 0");
  }

  /// Runs one tick at the current time: the due tasks, in order.
  void tick() {
    const hal::Nanoseconds now = clock_.now();
    const hal::Nanoseconds tick_start = stopwatch_();
    hal::Nanoseconds start = tick_start;
    for (std::size_t i = 0; i < N; ++i) {
      const FrameTask<System>& task = table_[i];
      if (ticks_ % std::uint64_t(task.divider) != std::uint64_t(task.offset)) continue;
      (system_.*task.run)(now);
      const hal::Nanoseconds end = stopwatch_();
      timing_[i].add(end - start, task.budget);
      start = end;
    }
    loop_.execution.add(start - tick_start);
    loop_.overruns += start - tick_start > period_;
    ++ticks_;
  }

  /// The wake-up latency of the tick about to run (see LoopTiming::wake): the deadline loop
  /// below records its own; a loop paced by something else records what it measured.
  void recordWake(hal::Nanoseconds lateness) { loop_.wake.add(lateness); }

  /// Runs ticks on absolute deadlines until system.finished() or max_ticks. Returns the ticks run.
  std::uint64_t run(std::uint64_t max_ticks) {
    struct Ticker {
      Executive& e;
      void tick() { e.tick(); }
      bool finished() const { return e.system_.finished(); }
      void idle() { e.system_.idle(); }
      void woke(hal::Nanoseconds lateness) { e.recordWake(lateness); }
    } ticker{*this};
    return runOnDeadlines(clock_, period_, max_ticks, ticker, late_ticks_);
  }

  const std::array<TaskTiming, N>& timing() const { return timing_; }
  const LoopTiming& loopTiming() const { return loop_; }
  const Table& table() const { return table_; }
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t lateTicks() const { return late_ticks_; }

 private:
  hal::Clock& clock_;
  System& system_;
  Table table_;
  hal::Nanoseconds period_;
  Stopwatch stopwatch_;
  std::array<TaskTiming, N> timing_{};
  LoopTiming loop_{};
  std::uint64_t ticks_ = 0;
  std::uint64_t late_ticks_ = 0;
};

}  // namespace teleloco::exec
