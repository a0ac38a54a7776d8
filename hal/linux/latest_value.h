#pragma once
/// @file latest_value.h
/// A lock-free single-producer/single-consumer channel that keeps only the newest value (a
/// triple buffer): a reader thread publishes device states, the loop takes the newest without
/// waiting, and neither side ever blocks the other or sees a torn value. For a stream where
/// only the latest sample matters — unlike a ring, nothing older is ever read.

#include <array>
#include <atomic>
#include <cstdint>

namespace teleloco::hal {

template <class T>
class LatestValue {
 public:
  /// Producer side.
  void publish(const T& value) {
    slots_[back_] = value;
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }
  /// Consumer side: true and the newest value if one was published since the last take.
  bool take(T& value) {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    value = slots_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x03;
  static constexpr std::uint8_t kFresh = 0x04;
  std::array<T, 3> slots_{};
  std::uint8_t back_ = 0;               // the producer's
  std::uint8_t front_ = 1;              // the consumer's
  std::atomic<std::uint8_t> middle_{2}; // the one in between, with the fresh flag
};

}  // namespace teleloco::hal
