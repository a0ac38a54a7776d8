#pragma once
/// @file link_supervisor.h
/// The graded loss policy of the station↔robot link (docs/protocols.md §4.4), one per side, on
/// that side's own clock: fresh messages within T1 are live; past T1 the side holds; past T2 the
/// link is lost (the safe state); a side that is unhealthy for any other reason (a fault) is in
/// the safe state as well. Recovery is deliberate: once fresh and healthy again, nothing moves
/// until the operator re-engages.

#include "hal/link.h"
#include "hal/time.h"

namespace teleloco::exec {

struct LinkTimeouts {
  hal::Nanoseconds hold = 20 * hal::kMillisecond;   ///< T1: hold past this gap
  hal::Nanoseconds lost = 200 * hal::kMillisecond;  ///< T2: the link is lost past this gap
};

/// Empty if usable, else what is wrong.
inline const char* validate(const LinkTimeouts& t) {
  if (!(t.hold >= 2 * hal::kMillisecond && t.hold <= hal::kSecond)) return "link hold timeout (T1) must be in [2, 1000] ms";
  if (!(t.lost > t.hold && t.lost <= 10 * hal::kSecond)) return "link lost timeout (T2) must be in (T1, 10000] ms";
  return "";
}

class LinkSupervisor {
 public:
  explicit LinkSupervisor(const LinkTimeouts& timeouts) : timeouts_(timeouts) {}

  /// Start-up: the first message counts as fresh from now, awaiting the first engagement.
  void start(hal::Nanoseconds now) {
    last_fresh_ = now;
    state_ = hal::LinkState::kAwaitingEngage;
  }

  /// Once per tick. fresh: a new message arrived this tick; healthy: no other fault now;
  /// engage: the operator's engagement is seen this tick (only leaves kAwaitingEngage).
  hal::LinkState update(hal::Nanoseconds now, bool fresh, bool healthy, bool engage) {
    if (fresh) last_fresh_ = now;
    const hal::Nanoseconds age = now - last_fresh_;
    if (!healthy || age > timeouts_.lost) {
      state_ = hal::LinkState::kLost;
    } else if (age > timeouts_.hold) {
      if (state_ != hal::LinkState::kLost) state_ = hal::LinkState::kHolding;
    } else if (state_ == hal::LinkState::kHolding || state_ == hal::LinkState::kLost) {
      state_ = hal::LinkState::kAwaitingEngage;
    } else if (state_ == hal::LinkState::kAwaitingEngage && engage) {
      state_ = hal::LinkState::kLive;
    }
    return state_;
  }

  /// The peer's view of the link lapsed (it holds or lost it) though this side's is live: nothing
  /// moves until the operator re-engages.
  void requireEngage() {
    if (state_ == hal::LinkState::kLive) state_ = hal::LinkState::kAwaitingEngage;
  }

  hal::LinkState state() const { return state_; }
  bool live() const { return state_ == hal::LinkState::kLive; }
  /// Since the newest fresh message [ns].
  hal::Nanoseconds age(hal::Nanoseconds now) const { return now - last_fresh_; }

 private:
  LinkTimeouts timeouts_;
  hal::Nanoseconds last_fresh_ = 0;
  hal::LinkState state_ = hal::LinkState::kAwaitingEngage;
};

}  // namespace teleloco::exec
