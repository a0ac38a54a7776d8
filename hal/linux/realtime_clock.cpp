#include "hal/linux/realtime_clock.h"

#include <cerrno>
#include <ctime>

namespace teleloco::hal {

Nanoseconds monotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanoseconds>(ts.tv_sec) * kSecond + ts.tv_nsec;
}

Nanoseconds RealTimeClock::now() const { return monotonicNow(); }

void RealTimeClock::sleepUntil(Nanoseconds deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / kSecond);
  ts.tv_nsec = static_cast<long>(deadline % kSecond);
  // Signals interrupt the sleep; the absolute deadline makes a retry exact. Bounded in practice
  // by the number of signals delivered before the deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace teleloco::hal
