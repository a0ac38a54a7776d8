#pragma once
/// @file time.h
/// Time in the HAL: integer nanoseconds on one monotonic time line, so that a simulated run is
/// bit-identical for the same inputs (no floating-point drift in the clock itself).

#include <cstdint>

namespace teleloco::hal {

using Nanoseconds = std::int64_t;

inline constexpr Nanoseconds kMillisecond = 1'000'000;
inline constexpr Nanoseconds kSecond = 1'000'000'000;

inline constexpr double toSeconds(Nanoseconds t) { return static_cast<double>(t) * 1e-9; }

}  // namespace teleloco::hal
