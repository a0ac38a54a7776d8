#pragma once
/// @file overrun_watch.h
/// The overrun policy of a loop, the robot's and the station's alike: a tick is late when it
/// starts more than 1.5 periods after the one before while the source that paces it kept its
/// own pace (an arm whose state ids advanced by more than one: the loop missed its cycles; a
/// deadline loop's clock). An arm that is itself slow is judged by the state watches, not here.
/// More than `limit` late ticks in a row is a fault; it clears with the next tick on time.

#include "hal/time.h"

namespace teleloco::exec {

class OverrunWatch {
 public:
  static constexpr int kMaxLimit = 1000;  ///< [ticks] the largest limit a configuration may set
  static constexpr hal::Nanoseconds kLate = hal::kMillisecond + hal::kMillisecond / 2;

  explicit OverrunWatch(int limit) : limit_(limit) {}
  /// Empty if usable, else what is wrong.
  static const char* validate(int limit) {
    return limit >= 0 && limit <= kMaxLimit ? "" : "overrun_limit must be in [0, 1000] ticks";
  }

  /// Once per tick: elapsed since the tick before; true while within the policy.
  bool update(hal::Nanoseconds elapsed, bool source_kept_pace) {
    late_in_row_ = elapsed > kLate && source_kept_pace ? late_in_row_ + 1 : 0;
    return late_in_row_ <= limit_;
  }

 private:
  int limit_;
  int late_in_row_ = 0;
};

}  // namespace teleloco::exec
