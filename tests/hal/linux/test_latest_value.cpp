// The triple buffer between a reader thread and the loop (hal/linux/latest_value.h): what the
// evdev readers and the station's status thread rely on. One thread: only what was published
// since the last take is taken, and only the newest. Two threads (and under ThreadSanitizer, the
// preset tsan): no torn value, never an older one after a newer, and the last one arrives.

#include "hal/linux/latest_value.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "tests/support/alloc_guard.h"

namespace teleloco::hal {
namespace {

/// Large enough that a copy is many stores: a torn copy would mix two sequence numbers.
struct Sample {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 31> copies{};
};

Sample sample(std::uint64_t sequence) {
  Sample s;
  s.sequence = sequence;
  s.copies.fill(sequence);
  return s;
}

bool whole(const Sample& s) {
  for (const std::uint64_t c : s.copies) {
    if (c != s.sequence) return false;
  }
  return true;
}

TEST(LatestValue, NothingIsTakenBeforeAPublish) {
  LatestValue<Sample> latest;
  Sample s = sample(7);
  EXPECT_FALSE(latest.take(s));
  EXPECT_EQ(s.sequence, 7u);  // untouched
}

TEST(LatestValue, AValueIsTakenOnceAndOnlyTheNewest) {
  LatestValue<Sample> latest;
  Sample s;
  latest.publish(sample(1));
  ASSERT_TRUE(latest.take(s));
  EXPECT_EQ(s.sequence, 1u);
  EXPECT_FALSE(latest.take(s));  // nothing new since
  EXPECT_EQ(s.sequence, 1u);

  for (std::uint64_t k = 2; k <= 5; ++k) latest.publish(sample(k));
  ASSERT_TRUE(latest.take(s));
  EXPECT_EQ(s.sequence, 5u);
  EXPECT_TRUE(whole(s));
  EXPECT_FALSE(latest.take(s));
}

TEST(LatestValue, PublishAndTakeAllocateNothing) {
  LatestValue<Sample> latest;
  Sample s;
  const test::AllocationGuard guard;
  for (std::uint64_t k = 1; k <= 1000; ++k) {
    latest.publish(sample(k));
    if (k % 3 == 0) (void)latest.take(s);
  }
  EXPECT_EQ(guard.count(), 0u);
}

TEST(LatestValue, TwoThreadsSeeNoTornOrOlderValueAndTheLastArrives) {
  constexpr std::uint64_t kPublished = 200'000;
  LatestValue<Sample> latest;
  std::atomic<bool> consuming{false};
  std::thread producer([&] {
    while (!consuming.load()) std::this_thread::yield();  // so that the two overlap
    for (std::uint64_t k = 1; k <= kPublished; ++k) latest.publish(sample(k));
  });

  // Bounded in time: a consumer that never sees the last value stops after 20 s and fails.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::uint64_t newest = 0, taken = 0, torn = 0, older = 0;
  Sample s;
  consuming = true;
  while (newest < kPublished && std::chrono::steady_clock::now() < give_up) {
    if (!latest.take(s)) continue;
    ++taken;
    if (!whole(s)) ++torn;
    if (s.sequence <= newest) ++older;
    newest = s.sequence > newest ? s.sequence : newest;
  }
  producer.join();

  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(older, 0u);
  EXPECT_EQ(newest, kPublished);
  std::printf("%llu of %llu values taken\n", static_cast<unsigned long long>(taken),
              static_cast<unsigned long long>(kPublished));
}

}  // namespace
}  // namespace teleloco::hal
