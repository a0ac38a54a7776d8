#include "hal/linux/realtime_clock.h"

#include <cerrno>
#include <cmath>
#include <ctime>
#include <stdexcept>

namespace teleloco::hal {

Nanoseconds monotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanoseconds>(ts.tv_sec) * kSecond + ts.tv_nsec;
}

Nanoseconds RealTimeClock::now() const { return monotonicNow(); }

namespace {

void sleepUntilMonotonic(Nanoseconds deadline) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / kSecond);
  ts.tv_nsec = static_cast<long>(deadline % kSecond);
  // Signals interrupt the sleep; the absolute deadline makes a retry exact. Bounded in practice
  // by the number of signals delivered before the deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

void RealTimeClock::sleepUntil(Nanoseconds deadline) { sleepUntilMonotonic(deadline); }

ScaledClock::ScaledClock(double scale) : scale_(scale), origin_(monotonicNow()) {
  if (!(scale > 0.0 && scale <= 1.0)) throw std::invalid_argument("time scale must be in (0, 1]");
}

Nanoseconds ScaledClock::now() const { return fromMonotonic(monotonicNow()); }

Nanoseconds ScaledClock::fromMonotonic(Nanoseconds t) const {
  return static_cast<Nanoseconds>(std::llround(static_cast<double>(t - origin_) * scale_));
}

void ScaledClock::sleepUntil(Nanoseconds deadline) {
  // Rounded up (and a nanosecond more): now() must read at least the deadline on return.
  sleepUntilMonotonic(origin_ + static_cast<Nanoseconds>(std::ceil(static_cast<double>(deadline) / scale_)) + 1);
}

}  // namespace teleloco::hal
