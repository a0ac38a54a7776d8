#pragma once
/// @file torque_safety.h
/// The safety stage every joint torque command of a torque-controlled arm leaves through
/// (libfranka's checkFinite + limitRate): a NaN/Inf guard that keeps the last safe torque and
/// reports a fault, the effort limits, and the torque-rate limit. One class for the follower's
/// joint impedance controller and the leader arm's controller alike.

#include <cstdint>

#include "control/model/types.h"

namespace teleloco {

enum class TorqueFault : unsigned char {
  kNone,
  kNonFinite,  ///< the wanted torque (or dt) was not finite: the last safe torque was kept
};

class TorqueSafety {
 public:
  /// tau_max: symmetric effort limits per joint [N·m], > 0. rate_max: torque-rate limit
  /// [N·m/s], > 0 (the arm's own, e.g. 1000 for the Panda). The stage starts at zero torque.
  TorqueSafety(const VecN& tau_max, double rate_max) : tau_max_(tau_max), rate_max_(rate_max) {}

  /// Restarts from tau [N·m] (e.g. the measured torque at start-up, or g(q)): the next command's
  /// rate limit starts from it. tau is clipped to the effort limits; a non-finite tau restarts
  /// from zero and reports kNonFinite. The tick counters are kept.
  void reset(const VecN& tau);

  /// One tick: the torque to send [N·m] for the wanted one over dt [s] > 0. A non-finite
  /// tau_wanted or dt keeps the last safe torque and reports kNonFinite for this tick; otherwise
  /// tau_wanted is clipped to ±tau_max and its change to ±rate_max·dt. Allocation-free.
  const VecN& apply(const VecN& tau_wanted, double dt);

  /// The last tick's fault (kNone after a good tick).
  TorqueFault fault() const { return fault_; }
  /// The torque last sent (or reset to) [N·m].
  const VecN& torque() const { return tau_; }
  const VecN& effortLimits() const { return tau_max_; }
  double rateLimit() const { return rate_max_; }

  /// Ticks since construction on which the input was not finite (the torque was held).
  std::uint64_t nonFiniteTicks() const { return non_finite_ticks_; }
  /// Ticks on which the effort limit clipped at least one joint.
  std::uint64_t effortLimitedTicks() const { return effort_limited_ticks_; }
  /// Ticks on which the rate limit held back at least one joint.
  std::uint64_t rateLimitedTicks() const { return rate_limited_ticks_; }

 private:
  VecN tau_max_;
  double rate_max_;
  VecN tau_ = VecN::Zero();
  TorqueFault fault_ = TorqueFault::kNone;
  std::uint64_t non_finite_ticks_ = 0;
  std::uint64_t effort_limited_ticks_ = 0;
  std::uint64_t rate_limited_ticks_ = 0;
};

/// Empty if the limits are usable for a TorqueSafety, else what is wrong (names the quantity
/// and its unit).
const char* validateTorqueLimits(const VecN& tau_max, double rate_max);

}  // namespace teleloco
