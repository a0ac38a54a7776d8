#include "sim_hal/devices/memory_can_bus.h"

namespace teleloco::sim {

MemoryCanBus::MemoryCanBus() {
  for (Endpoint& e : endpoints_) e.bus_ = this;
}

void MemoryCanBus::setBusOff(bool off) {
  bus_off_ = off;
  for (Endpoint& e : endpoints_) {
    e.status_.bus_off = off;
    if (off) ++e.status_.error_frames;
  }
}

void MemoryCanBus::setErrorPassive(bool passive) {
  for (Endpoint& e : endpoints_) {
    e.status_.error_passive = passive;
    if (passive) ++e.status_.error_frames;
  }
}

can::SendResult MemoryCanBus::Endpoint::send(const can::Frame& frame) {
  if (bus_->bus_off_) return can::SendResult::kError;
  if (tx_full_) return can::SendResult::kQueueFull;
  ++bus_->frames_;
  for (Endpoint& other : bus_->endpoints_) {
    if (&other != this) other.deliver(frame);
  }
  return can::SendResult::kOk;
}

void MemoryCanBus::Endpoint::deliver(const can::Frame& frame) {
  if (count_ == kQueueSize) {
    ++status_.rx_overflow;
    return;
  }
  queue_[(head_ + count_) % kQueueSize] = frame;
  ++count_;
}

bool MemoryCanBus::Endpoint::receive(can::Frame& frame) {
  if (count_ == 0) return false;
  frame = queue_[head_];
  head_ = (head_ + 1) % kQueueSize;
  --count_;
  return true;
}

}  // namespace teleloco::sim
