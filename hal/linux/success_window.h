#pragma once
/// @file success_window.h
/// The fraction of the last 100 cycles that succeeded — the vendor's control_command_success_rate,
/// kept by the arm for commands and by the controller for states.

#include <array>
#include <cstdint>

namespace teleloco::wire {

class SuccessWindow {
 public:
  static constexpr int kSize = 100;

  void record(bool success) {
    const std::uint8_t value = success ? 1 : 0;
    sum_ += value - marks_[std::size_t(next_)];
    marks_[std::size_t(next_)] = value;
    next_ = (next_ + 1) % kSize;
    if (filled_ < kSize) ++filled_;
  }
  /// count failures in a row; only the last kSize can matter, so the loop is bounded by it.
  void recordFailures(std::uint64_t count) {
    for (std::uint64_t i = 0; i < count && i < std::uint64_t{kSize}; ++i) record(false);
  }
  /// [0, 1]; 0 before anything was recorded.
  double rate() const { return filled_ == 0 ? 0.0 : static_cast<double>(sum_) / filled_; }
  void clear() { *this = SuccessWindow{}; }

 private:
  std::array<std::uint8_t, kSize> marks_{};
  int next_ = 0;
  int filled_ = 0;
  int sum_ = 0;
};

}  // namespace teleloco::wire
