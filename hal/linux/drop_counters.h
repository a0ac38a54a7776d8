#pragma once
/// @file drop_counters.h
/// Dropped messages counted by reason, for any protocol whose decoder names its reasons in an
/// enum that starts with kNone (accepted) and ends with kCount. Each protocol keeps its own
/// reasons and their names (wire::DropReason for the framed protocols, udpcan::DropReason for
/// CAN over UDP); the counting is this one piece. No allocation, no exceptions.

#include <array>
#include <cstddef>
#include <cstdint>

namespace teleloco::wire {

template <class Reason>
struct DropCountersOf {
  static_assert(static_cast<std::size_t>(Reason::kNone) == 0, "total() leaves out the first reason, kNone");

  std::array<std::uint64_t, static_cast<std::size_t>(Reason::kCount)> by_reason{};

  void count(Reason reason) { ++by_reason[static_cast<std::size_t>(reason)]; }
  std::uint64_t operator[](Reason reason) const { return by_reason[static_cast<std::size_t>(reason)]; }
  /// All drops: every reason but kNone.
  std::uint64_t total() const {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < by_reason.size(); ++i) sum += by_reason[i];
    return sum;
  }
};

}  // namespace teleloco::wire
