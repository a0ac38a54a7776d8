// The cyclic executive, its frame table and counters, over a fake clock.
#include <gtest/gtest.h>

#include <vector>

#include "firmware/executive/executive.h"
#include "hal/linux/realtime_clock.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::exec {
namespace {

// A clock that only moves when slept on, as the lockstep clock does.
class ManualClock final : public hal::Clock {
 public:
  hal::Nanoseconds now() const override { return now_; }
  void sleepUntil(hal::Nanoseconds deadline) override {
    if (deadline > now_) now_ = deadline + oversleep;
    ++sleeps;
  }
  hal::Nanoseconds now_ = 0;
  hal::Nanoseconds oversleep = 0;  ///< how late each wake-up is
  int sleeps = 0;
};

// A stopwatch the test controls: each task "takes" a programmed time.
hal::Nanoseconds g_stopwatch = 0;
hal::Nanoseconds fakeStopwatch() { return g_stopwatch; }

struct Recorder {
  std::vector<std::pair<char, hal::Nanoseconds>> calls;
  hal::Nanoseconds cost_a = 1'000, cost_b = 30'000;
  int finish_after = 1 << 30;
  void a(hal::Nanoseconds now) { calls.emplace_back('a', now); g_stopwatch += cost_a; }
  void b(hal::Nanoseconds now) { calls.emplace_back('b', now); g_stopwatch += cost_b; }
  void c(hal::Nanoseconds now) { calls.emplace_back('c', now); }
  bool finished() const { return int(calls.size()) >= finish_after; }
  void idle() {}
};

using Table = std::array<FrameTask<Recorder>, 3>;
const Table kTable = {{{"a", 1, 0, 2'000, &Recorder::a},
                       {"b", 4, 1, 20'000, &Recorder::b},
                       {"c", 20, 19, 1'000, &Recorder::c}}};

TEST(Executive, RunsEachTaskAtItsDividerAndOffsetInTableOrder) {
  ManualClock clock;
  Recorder system;
  Executive<Recorder, 3> executive(clock, system, kTable, hal::kMillisecond, &fakeStopwatch);
  EXPECT_EQ(executive.run(40), 40u);
  int a = 0, b = 0, c = 0;
  for (const auto& [task, now] : system.calls) {
    const hal::Nanoseconds tick = now / hal::kMillisecond;
    if (task == 'a') ++a;
    if (task == 'b') { ++b; EXPECT_EQ(tick % 4, 1); }
    if (task == 'c') { ++c; EXPECT_EQ(tick % 20, 19); }
  }
  EXPECT_EQ(a, 40);
  EXPECT_EQ(b, 10);
  EXPECT_EQ(c, 2);
  // Order inside a tick: a before b before c.
  EXPECT_EQ(system.calls[1].first, 'a');
  EXPECT_EQ(system.calls[2].first, 'b');
  // Absolute deadlines: the clock is at 39 ms when the 40th tick runs... and sleeps 40 times.
  EXPECT_EQ(clock.sleeps, 40);
  EXPECT_EQ(clock.now(), 40 * hal::kMillisecond);
}

TEST(Executive, CountsExecutionTimeAndOverrunsPerTask) {
  ManualClock clock;
  Recorder system;
  Executive<Recorder, 3> executive(clock, system, kTable, hal::kMillisecond, &fakeStopwatch);
  executive.run(8);
  const TaskTiming& a = executive.timing()[0];
  const TaskTiming& b = executive.timing()[1];
  EXPECT_EQ(a.runs, 8u);
  EXPECT_EQ(a.overruns, 0u);      // 1 µs against a 2 µs budget
  EXPECT_EQ(a.max, 1'000);
  EXPECT_EQ(b.runs, 2u);
  EXPECT_EQ(b.overruns, 2u);      // 30 µs against 20 µs
  EXPECT_DOUBLE_EQ(b.meanMicroseconds(), 30.0);
  EXPECT_EQ(b.histogram[5], 2u);  // in [20, 50) µs
  const LoopTiming& loop = executive.loopTiming();
  EXPECT_EQ(loop.execution.count(), 8u);
  EXPECT_EQ(loop.execution.max(), 31'000);
  EXPECT_EQ(loop.execution.bucket(1), 6u);   // a alone: 1 µs
  EXPECT_EQ(loop.execution.bucket(31), 2u);  // a and b
  EXPECT_EQ(loop.overruns, 0u);              // 31 µs of a 1 ms period
}

TEST(Executive, MeasuresEveryWakeUpAgainstItsDeadline) {
  ManualClock clock;
  clock.oversleep = 7'400;
  Recorder system;
  system.cost_b = 0;
  Executive<Recorder, 3> executive(clock, system, kTable, hal::kMillisecond, &fakeStopwatch);
  executive.run(10);
  const LatencyHistogram& wake = executive.loopTiming().wake;
  EXPECT_EQ(wake.count(), 10u);  // a wake-up after each tick's sleep
  EXPECT_EQ(wake.bucket(7), 10u);
  EXPECT_EQ(wake.max(), 7'400);
  EXPECT_EQ(wake.quantile(0.5), 8'000);  // the bucket's upper edge: a bound
}

TEST(LatencyHistogram, QuantilesAreBucketEdgesAndTheTailGoesToOverflows) {
  LatencyHistogram h;
  for (int k = 0; k < 990; ++k) h.add(2'500);  // 2.5 µs
  for (int k = 0; k < 9; ++k) h.add(40'000);   // 40 µs
  h.add(3 * hal::kMillisecond);                // past the last bucket
  h.add(-5);                                   // early: 0
  EXPECT_EQ(h.count(), 1001u);
  EXPECT_EQ(h.overflows(), 1u);
  EXPECT_EQ(h.bucket(0), 1u);
  EXPECT_EQ(h.quantile(0.5), 3'000);
  EXPECT_EQ(h.quantile(0.99), 3'000);     // 991 of 1001 at or below 3 µs
  EXPECT_EQ(h.quantile(0.999), 41'000);
  EXPECT_EQ(h.quantile(1.0), 3 * hal::kMillisecond);  // among the overflows: the maximum
  EXPECT_EQ(LatencyHistogram().quantile(0.5), 0);
}

TEST(Executive, StopsWhenTheSystemIsFinished) {
  ManualClock clock;
  Recorder system;
  system.finish_after = 5;  // calls: a, a b, a, a -> 5 after tick 3 (0-based 3)
  Executive<Recorder, 3> executive(clock, system, kTable, hal::kMillisecond, &fakeStopwatch);
  EXPECT_EQ(executive.run(100), 4u);
}

TEST(Executive, RejectsABadTable) {
  ManualClock clock;
  Recorder system;
  Table bad = kTable;
  bad[1].offset = 4;  // must be < divider
  EXPECT_THROW((Executive<Recorder, 3>(clock, system, bad, hal::kMillisecond, &fakeStopwatch)),
               std::invalid_argument);
  bad = kTable;
  bad[0].divider = 0;
  EXPECT_THROW((Executive<Recorder, 3>(clock, system, bad, hal::kMillisecond, &fakeStopwatch)),
               std::invalid_argument);
}

struct Quiet {
  double sum = 0.0;
  void work(hal::Nanoseconds now) { sum += double(now); }
  bool finished() const { return false; }
  void idle() {}
};

TEST(Executive, TickAllocatesNothing) {
  ManualClock clock;
  Quiet system;
  const std::array<FrameTask<Quiet>, 2> table = {{{"w", 1, 0, 1000, &Quiet::work},
                                                  {"v", 7, 3, 1000, &Quiet::work}}};
  Executive<Quiet, 2> executive(clock, system, table, hal::kMillisecond, &fakeStopwatch);
  test::AllocationGuard guard;
  executive.run(10'000);
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_GT(system.sum, 0.0);
}

TEST(RealTimeClock, SleepsUntilAnAbsoluteDeadline) {
  hal::RealTimeClock clock;
  hal::Nanoseconds deadline = clock.now();
  for (int i = 0; i < 20; ++i) {
    deadline += hal::kMillisecond;
    clock.sleepUntil(deadline);
    EXPECT_GE(clock.now(), deadline);
  }
  const hal::Nanoseconds past = clock.now() - hal::kSecond;
  clock.sleepUntil(past);  // returns at once
  EXPECT_GE(clock.now(), past);
}

TEST(ScaledClock, RunsAtItsScaleAndSleepsToItsOwnDeadlines) {
  hal::ScaledClock clock(0.25);
  EXPECT_LT(clock.now(), hal::kMillisecond) << "it starts at its origin";
  const hal::Nanoseconds wall_start = hal::monotonicNow();
  hal::Nanoseconds deadline = clock.now();
  for (int i = 0; i < 10; ++i) {
    deadline += hal::kMillisecond;
    clock.sleepUntil(deadline);
    EXPECT_GE(clock.now(), deadline);
  }
  // 10 ms of its time took at least 40 ms of real time.
  EXPECT_GE(hal::monotonicNow() - wall_start, 40 * hal::kMillisecond - hal::kMillisecond / 4);
  EXPECT_THROW(hal::ScaledClock(0.0), std::invalid_argument);
  EXPECT_THROW(hal::ScaledClock(1.5), std::invalid_argument);
}

TEST(TaskTiming, QuantileBoundFindsTheBucket) {
  TaskTiming t;
  for (int i = 0; i < 98; ++i) t.add(1'500, 10'000);  // [1, 2) µs
  t.add(7'000, 10'000);                                // [5, 10) µs
  t.add(70'000, 10'000);                               // [50, 100) µs
  EXPECT_DOUBLE_EQ(t.quantileBoundMicroseconds(0.5), 2.0);
  EXPECT_DOUBLE_EQ(t.quantileBoundMicroseconds(0.985), 10.0);
  EXPECT_DOUBLE_EQ(t.quantileBoundMicroseconds(0.995), 100.0);
  EXPECT_EQ(t.overruns, 1u);
}

}  // namespace
}  // namespace teleloco::exec
