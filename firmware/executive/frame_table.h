#pragma once
/// @file frame_table.h
/// The executive's static frame table (ArduPilot SCHED_TASK, crazyflie RATE_DO_EXECUTE): each
/// task has a name, a tick divider, an offset and a time budget, and counts its own execution
/// times and overruns in a fixed-bucket histogram.

#include <array>
#include <cstdint>

#include "hal/time.h"

namespace teleloco::exec {

/// One row of the frame table: run() of System every `divider` ticks, at ticks with
/// tick % divider == offset, expected to finish within `budget`.
template <class System>
struct FrameTask {
  const char* name;
  int divider;
  int offset;
  hal::Nanoseconds budget;
  void (System::*run)(hal::Nanoseconds now);
};

/// Execution-time counters of one task. Bucket k counts runs shorter than kBucketLimits[k]; the
/// last bucket takes the rest.
struct TaskTiming {
  static constexpr std::array<hal::Nanoseconds, 8> kBucketLimits = {
      1'000, 2'000, 5'000, 10'000, 20'000, 50'000, 100'000, 1'000'000};
  std::uint64_t runs = 0;
  std::uint64_t overruns = 0;  ///< runs longer than the task's budget
  hal::Nanoseconds total = 0;
  hal::Nanoseconds max = 0;
  std::array<std::uint64_t, kBucketLimits.size() + 1> histogram{};

  void add(hal::Nanoseconds elapsed, hal::Nanoseconds budget) {
    ++runs;
    total += elapsed;
    if (elapsed > max) max = elapsed;
    if (elapsed > budget) ++overruns;
    std::size_t k = 0;
    while (k < kBucketLimits.size() && elapsed >= kBucketLimits[k]) ++k;
    ++histogram[k];
  }
  double meanMicroseconds() const { return runs ? 1e-3 * double(total) / double(runs) : 0.0; }
  /// The upper limit of the bucket holding the q-quantile of the runs [µs]; past the last bucket,
  /// the longest run seen.
  double quantileBoundMicroseconds(double q) const {
    const auto target = static_cast<std::uint64_t>(q * double(runs));
    std::uint64_t seen = 0;
    for (std::size_t k = 0; k < kBucketLimits.size(); ++k) {
      seen += histogram[k];
      if (seen > target) return 1e-3 * double(kBucketLimits[k]);
    }
    return 1e-3 * double(max);
  }
};

template <class System>
int validateTable(const FrameTask<System>* tasks, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    const FrameTask<System>& t = tasks[i];
    if (t.divider < 1 || t.offset < 0 || t.offset >= t.divider || t.budget <= 0 || !t.run) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace teleloco::exec
