#pragma once
/// @file loopback_link.h
/// The station↔robot link inside one process: two fixed delay lines, one each way, that deliver
/// each message a set number of receive calls after it was sent (the transport's latency in
/// ticks), the newest when several are due; messages can be lost on purpose (tests). Its two
/// ends are the same HAL devices the UDP transport implements.

#include <array>
#include <cstdint>

#include "hal/link.h"
#include "hal/linux/success_window.h"

namespace teleloco::sim {

inline constexpr int kMaxLinkLatency = 64;  ///< ticks

/// One direction: a ring of slots indexed by the receiver's tick.
template <class Message>
class DelayLine {
 public:
  explicit DelayLine(int latency) : latency_(latency < 0 ? 0 : (latency >= kMaxLinkLatency ? kMaxLinkLatency - 1 : latency)) {}

  void send(const Message& message) {
    if (drop_next_ > 0) {
      --drop_next_;
      return;
    }
    Slot& slot = slots_[std::size_t((clock_ + latency_) % kMaxLinkLatency)];
    slot.message = message;
    slot.full = true;
  }
  /// Called once per tick by the receiver: advances this line's time by one tick.
  bool receive(Message& message) {
    Slot& slot = slots_[std::size_t(clock_ % kMaxLinkLatency)];
    ++clock_;
    if (!slot.full) return false;
    slot.full = false;
    message = slot.message;
    return true;
  }
  void dropNext(int count) { drop_next_ = count; }
  /// Later messages only: the ones already in flight keep their delay.
  void setLatency(int latency) { latency_ = latency < 0 ? 0 : (latency >= kMaxLinkLatency ? kMaxLinkLatency - 1 : latency); }
  int latency() const { return latency_; }

 private:
  struct Slot {
    Message message{};
    bool full = false;
  };
  int latency_;
  int drop_next_ = 0;
  long long clock_ = 0;
  std::array<Slot, kMaxLinkLatency> slots_{};
};

template <class Out, class In>
class LoopbackLinkEnd final : public hal::LifecycleDevice<hal::LinkEnd<Out, In>> {
 public:
  LoopbackLinkEnd(const char* name, DelayLine<Out>& out, DelayLine<In>& in) : name_(name), out_(out), in_(in) {}

  const char* name() const override { return name_; }
  hal::Status send(const Out& message) override {
    if (!this->lifecycle_.active()) return hal::Status::kError;
    out_.send(message);
    return hal::Status::kOk;
  }
  hal::Status receive(In& message) override {
    if (!this->lifecycle_.active()) return hal::Status::kError;
    const bool fresh = in_.receive(message);
    window_.record(fresh);
    quality_.received += fresh ? 1u : 0u;
    return fresh ? hal::Status::kOk : hal::Status::kError;
  }
  hal::LinkQuality quality() const override {
    hal::LinkQuality q = quality_;
    q.success_rate = static_cast<float>(window_.rate());
    q.round_trip = 1e-3 * double(out_.latency() + in_.latency());  // ticks of 1 ms, by construction
    return q;
  }

 private:
  const char* name_;
  DelayLine<Out>& out_;
  DelayLine<In>& in_;
  wire::SuccessWindow window_;
  hal::LinkQuality quality_{};
};

/// Both ends and both lines.
class LoopbackLink {
 public:
  explicit LoopbackLink(int latency = 1) : commands_(latency), statuses_(latency) {}

  hal::StationLink& station() { return station_; }
  hal::RobotLink& robot() { return robot_; }
  DelayLine<hal::LinkCommand>& commands() { return commands_; }
  DelayLine<hal::LinkStatus>& statuses() { return statuses_; }

 private:
  DelayLine<hal::LinkCommand> commands_;
  DelayLine<hal::LinkStatus> statuses_;
  LoopbackLinkEnd<hal::LinkCommand, hal::LinkStatus> station_{"station link (loopback)", commands_, statuses_};
  LoopbackLinkEnd<hal::LinkStatus, hal::LinkCommand> robot_{"robot link (loopback)", statuses_, commands_};
};

}  // namespace teleloco::sim
