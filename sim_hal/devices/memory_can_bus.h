#pragma once
/// @file memory_can_bus.h
/// An in-memory CAN bus for host tests (no AF_CAN in this machine's kernel): up to four
/// endpoints, each a can::Transport; a frame sent by one is delivered to every other one, in
/// order, as on a real bus. Fault injection: bus-off and error-passive (seen by every endpoint),
/// and a full transmit queue at one endpoint. Fixed-size queues, nothing allocated after
/// construction; single-threaded (the lockstep tests step both ends in one thread).

#include <array>
#include <cstddef>

#include "hal/linux/can_transport.h"

namespace teleloco::sim {

class MemoryCanBus {
 public:
  static constexpr int kMaxEndpoints = 4;
  static constexpr std::size_t kQueueSize = 512;  ///< frames waiting at one endpoint

  class Endpoint final : public can::Transport {
   public:
    can::SendResult send(const can::Frame& frame) override;
    bool receive(can::Frame& frame) override;
    const can::BusStatus& status() const override { return status_; }
    /// Fault injection: sends fail with kQueueFull while set.
    void setTransmitQueueFull(bool full) { tx_full_ = full; }
    std::size_t pending() const { return count_; }

   private:
    friend class MemoryCanBus;
    void deliver(const can::Frame& frame);
    MemoryCanBus* bus_ = nullptr;
    std::array<can::Frame, kQueueSize> queue_{};
    std::size_t head_ = 0;
    std::size_t count_ = 0;
    can::BusStatus status_{};
    bool tx_full_ = false;
  };

  MemoryCanBus();
  MemoryCanBus(const MemoryCanBus&) = delete;
  MemoryCanBus& operator=(const MemoryCanBus&) = delete;

  Endpoint& endpoint(int index) { return endpoints_[std::size_t(index)]; }
  /// Every endpoint reports bus-off (and sends fail) while set; clearing it is a recovery.
  void setBusOff(bool off);
  void setErrorPassive(bool passive);
  std::uint64_t framesCarried() const { return frames_; }

 private:
  std::array<Endpoint, kMaxEndpoints> endpoints_{};
  bool bus_off_ = false;
  std::uint64_t frames_ = 0;
};

}  // namespace teleloco::sim
