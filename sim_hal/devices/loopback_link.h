#pragma once
/// @file loopback_link.h
/// The leader–follower link inside one process: a fixed queue that delivers each message a set
/// number of receive calls after it was sent (the transport's latency in ticks), newest first
/// when several are due. A real UDP or CAN transport plugs into the same interface.

#include <array>

#include "hal/link.h"

namespace teleloco::sim {

class LoopbackLink final : public hal::LifecycleDevice<hal::LeaderFollowerLink> {
 public:
  static constexpr int kMaxLatency = 32;
  /// latency: ticks between send and delivery, 0…kMaxLatency − 1.
  explicit LoopbackLink(int latency = 1) : latency_(latency < 0 ? 0 : (latency >= kMaxLatency ? kMaxLatency - 1 : latency)) {}

  const char* name() const override { return "loopback link"; }

  hal::Status send(const hal::LinkMessage& message) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    Slot& slot = slots_[std::size_t((clock_ + latency_) % kMaxLatency)];
    slot.message = message;
    slot.full = true;
    return hal::Status::kOk;
  }
  /// Called once per tick by the receiver: advances the link's time by one tick.
  hal::Status receive(hal::LinkMessage& message) override {
    if (!lifecycle_.active()) return hal::Status::kError;
    Slot& slot = slots_[std::size_t(clock_ % kMaxLatency)];
    ++clock_;
    if (!slot.full) return hal::Status::kError;
    slot.full = false;
    message = slot.message;
    return hal::Status::kOk;
  }

 private:
  struct Slot {
    hal::LinkMessage message{};
    bool full = false;
  };
  int latency_;
  long long clock_ = 0;
  std::array<Slot, kMaxLatency> slots_{};
};

}  // namespace teleloco::sim
