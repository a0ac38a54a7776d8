#pragma once
/// @file latency_histogram.h
/// A fixed histogram of times in 1 µs buckets, as cyclictest keeps (`-h`): the loop's wake-up
/// latency and its tick's execution time go into one each, every tick, with no allocation. Times
/// past the last bucket are counted as overflows; the maximum is exact; quantiles are the upper
/// edge of their bucket, so "p99 ≤ 12 µs" is a bound, never an underestimate.

#include <array>
#include <cstddef>
#include <cstdint>

#include "hal/time.h"

namespace teleloco::exec {

class LatencyHistogram {
 public:
  static constexpr std::size_t kBuckets = 1000;  ///< [0, 1) µs … [999, 1000) µs
  static constexpr hal::Nanoseconds kBucketWidth = 1'000;

  /// A negative time (a wake before its deadline) counts as 0.
  void add(hal::Nanoseconds t) {
    if (t < 0) t = 0;
    ++count_;
    total_ += t;
    if (t > max_) max_ = t;
    const auto k = static_cast<std::uint64_t>(t / kBucketWidth);
    if (k < kBuckets) {
      ++buckets_[k];
    } else {
      ++overflows_;
    }
  }

  std::uint64_t count() const { return count_; }
  std::uint64_t overflows() const { return overflows_; }  ///< ≥ 1 ms
  hal::Nanoseconds max() const { return max_; }
  hal::Nanoseconds total() const { return total_; }
  double meanMicroseconds() const { return count_ ? 1e-3 * double(total_) / double(count_) : 0.0; }
  std::uint64_t bucket(std::size_t k) const { return buckets_[k]; }

  /// The smallest bucket edge below which at least q of the times lie [ns]; the maximum if that
  /// falls among the overflows; 0 with no times.
  hal::Nanoseconds quantile(double q) const {
    if (count_ == 0) return 0;
    const double wanted = q * double(count_);
    std::uint64_t seen = 0;
    for (std::size_t k = 0; k < kBuckets; ++k) {
      seen += buckets_[k];
      if (seen > 0 && double(seen) >= wanted) return hal::Nanoseconds(k + 1) * kBucketWidth;
    }
    return max_;
  }
  double quantileMicroseconds(double q) const { return 1e-3 * double(quantile(q)); }
  double maxMicroseconds() const { return 1e-3 * double(max_); }

 private:
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::uint64_t overflows_ = 0;
  hal::Nanoseconds total_ = 0;
  hal::Nanoseconds max_ = 0;
};

/// What the executive measures of its loop, every tick.
struct LoopTiming {
  /// Wake-up latency on the loop's clock: actual wake − deadline (a loop on deadlines), or tick
  /// start − the pacing state's arrival at the socket (a loop paced by the arm). Real time when
  /// the clock's time scale is 1, as deployed; 0 on the simulator's lockstep clock.
  LatencyHistogram wake;
  /// The tick's execution time on the computer's monotonic clock.
  LatencyHistogram execution;
  std::uint64_t overruns = 0;  ///< ticks whose execution took longer than the period
};

}  // namespace teleloco::exec
