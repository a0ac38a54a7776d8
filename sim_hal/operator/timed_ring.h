#pragma once
/// @file timed_ring.h
/// A fixed-capacity history of time-stamped values: what the operator saw (or planned) a
/// reaction delay ago. No allocation after construction.

#include <array>
#include <cstddef>

namespace teleloco::sim {

template <typename T, std::size_t N>
class TimedRing {
 public:
  void push(double time, const T& value) {
    head_ = (head_ + 1) % N;
    times_[head_] = time;
    values_[head_] = value;
    if (count_ < N) ++count_;
  }
  bool empty() const { return count_ == 0; }
  /// The newest entry stamped at or before `time` (the oldest kept if none is that old).
  const T& at(double time) const {
    std::size_t i = head_;
    for (std::size_t k = 1; k < count_; ++k) {
      if (times_[i] <= time + 1e-9) return values_[i];
      i = (i + N - 1) % N;
    }
    return values_[i];
  }
  /// The time stamp at(time) returns.
  double timeAt(double time) const {
    std::size_t i = head_;
    for (std::size_t k = 1; k < count_; ++k) {
      if (times_[i] <= time + 1e-9) return times_[i];
      i = (i + N - 1) % N;
    }
    return times_[i];
  }
  const T& newest() const { return values_[head_]; }

 private:
  std::array<double, N> times_{};
  std::array<T, N> values_{};
  std::size_t head_ = N - 1;
  std::size_t count_ = 0;
};

}  // namespace teleloco::sim
