#include "firmware/programs/stop_signal.h"

#include <csignal>
#include <cmath>

namespace teleloco::programs {
namespace {

std::atomic<int> g_signal{0};
std::atomic<int> g_fault_requests{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void onStopSignal(int signal) { g_signal.store(signal, std::memory_order_relaxed); }
extern "C" void onFaultSignal(int) { g_fault_requests.fetch_add(1, std::memory_order_relaxed); }

}  // namespace

void installStopSignals() {
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  (void)sigaction(SIGINT, &action, nullptr);
  (void)sigaction(SIGTERM, &action, nullptr);
  struct sigaction fault {};
  fault.sa_handler = onFaultSignal;
  sigemptyset(&fault.sa_mask);
  (void)sigaction(SIGUSR1, &fault, nullptr);
}

bool takeUserSignal() {
  int pending = g_fault_requests.load(std::memory_order_relaxed);
  while (pending > 0 && !g_fault_requests.compare_exchange_weak(pending, pending - 1)) {
  }
  return pending > 0;
}

bool stopRequested() { return g_signal.load(std::memory_order_relaxed) != 0; }
int stopSignal() { return g_signal.load(std::memory_order_relaxed); }

hal::Status SignalEngageKey::read(hal::KeyState& state) {
  if (!lifecycle_.active()) return hal::Status::kError;
  const hal::Nanoseconds now = clock_.now();
  if (takeUserSignal()) until_ = now + kHeld;
  state.held = now < until_ ? std::uint8_t(1u << hal::kKeyEngage) : std::uint8_t{0};
  state.stamp = 0;  // a level, not an input event: no event stamp to judge (read within the tick)
  state.faults = hal::kFaultNone;
  return hal::Status::kOk;
}

StopCondition::StopCondition(const hal::Clock& clock, double duration_seconds)
    : clock_(clock),
      end_(duration_seconds > 0.0 ? clock.now() + static_cast<hal::Nanoseconds>(std::llround(duration_seconds * 1e9))
                                  : 0) {}

bool StopCondition::finished() const { return stopRequested() || (end_ != 0 && clock_.now() >= end_); }

}  // namespace teleloco::programs
