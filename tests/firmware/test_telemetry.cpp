// The telemetry path: the SPSC ring across two threads, the CSV format, the writer, and the
// simulated leader–follower link.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "firmware/telemetry/csv_log_writer.h"
#include "sim_hal/devices/loopback_link.h"
#include "sim_hal/devices/sim_clock.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::exec {
namespace {

TEST(SpscRing, KeepsOrderAndCapacity) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));  // full: nothing overwritten
  int x = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(x));
    EXPECT_EQ(x, i);
  }
  EXPECT_FALSE(ring.pop(x));
}

TEST(SpscRing, TwoThreadsLoseNothing) {
  auto ring = std::make_unique<SpscRing<std::uint64_t, 256>>();
  constexpr std::uint64_t kCount = 200'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount; ++i) {
      while (!ring->push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0, value = 0;
  while (expected < kCount) {
    if (ring->pop(value)) {
      ASSERT_EQ(value, expected);
      ++expected;
    }
  }
  producer.join();
}

TEST(SpscRing, PushAllocatesNothing) {
  auto ring = std::make_unique<TelemetryRing>();
  TelemetryRecord r;
  test::AllocationGuard guard;
  for (int i = 0; i < 10'000; ++i) {
    r.time = i;
    ASSERT_TRUE(ring->push(r));
    ASSERT_TRUE(ring->pop(r));
  }
  EXPECT_EQ(guard.count(), 0u);
}

TEST(CsvFormat, HeaderAndLinesHaveTheSameColumns) {
  TelemetryRecord r;
  r.time = 1'500'000'000;
  r.q[6] = 0.125;
  r.manipulability = 0.0875;
  r.truth_tip[0] = std::nan("");
  const std::string header = csvHeader();
  const std::string line = csvLine(r);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(line.begin(), line.end(), ','));
  EXPECT_EQ(header.rfind("time,control_mode,", 0), 0u);
  EXPECT_NE(header.find(",q6,"), std::string::npos);
  EXPECT_EQ(line.rfind("1.5,", 0), 0u);
  EXPECT_NE(line.find(",0.125,"), std::string::npos);
  EXPECT_NE(line.find("nan"), std::string::npos);
}

TEST(CsvLogWriter, WritesEveryRecordInOrder) {
  const std::string path = (std::filesystem::temp_directory_path() / "teleloco_test_log.csv").string();
  auto ring = std::make_unique<TelemetryRing>();
  {
    CsvLogWriter writer(path, *ring);
    writer.start();
    TelemetryRecord r;
    for (int i = 0; i < 10'000; ++i) {
      r.time = hal::Nanoseconds(i) * hal::kMillisecond;
      while (!ring->push(r)) std::this_thread::yield();
    }
    writer.stop();
    EXPECT_EQ(writer.written(), 10'000u);
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, csvHeader());
  int rows = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    double t = 0;
    fields >> t;
    EXPECT_NEAR(t, rows * 1e-3, 1e-9);
    ++rows;
  }
  EXPECT_EQ(rows, 10'000);
  std::filesystem::remove(path);
}

TEST(CsvLogWriter, AnUnwritablePathIsAClearError) {
  auto ring = std::make_unique<TelemetryRing>();
  try {
    CsvLogWriter writer("/nonexistent-folder/log.csv", *ring);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/log.csv"), std::string::npos);
  }
}

TEST(LoopbackLink, DeliversAfterItsLatencyBothWaysAndLosesOnRequest) {
  sim::LoopbackLink link(2);
  hal::StationLink& station = link.station();
  hal::RobotLink& robot = link.robot();
  ASSERT_EQ(station.configure(), hal::Status::kOk);
  ASSERT_EQ(robot.configure(), hal::Status::kOk);
  hal::LinkCommand out, in;
  EXPECT_EQ(station.send(out), hal::Status::kError);  // not active yet
  ASSERT_EQ(station.activate(), hal::Status::kOk);
  ASSERT_EQ(robot.activate(), hal::Status::kOk);
  // Each tick: send the tick's message (its epoch says which), then receive.
  for (std::uint32_t tick = 0; tick < 10; ++tick) {
    out.epoch = tick;
    ASSERT_EQ(station.send(out), hal::Status::kOk);
    hal::LinkStatus status;
    status.epoch = 100 + tick;
    ASSERT_EQ(robot.send(status), hal::Status::kOk);
    const hal::Status got = robot.receive(in);
    hal::LinkStatus back;
    const hal::Status got_back = station.receive(back);
    if (tick < 2) {
      EXPECT_EQ(got, hal::Status::kError);
      EXPECT_EQ(got_back, hal::Status::kError);
    } else {
      ASSERT_EQ(got, hal::Status::kOk);
      EXPECT_EQ(in.epoch, tick - 2);
      ASSERT_EQ(got_back, hal::Status::kOk);
      EXPECT_EQ(back.epoch, 100 + tick - 2);
    }
  }
  EXPECT_DOUBLE_EQ(robot.quality().round_trip, 4e-3);
  link.commands().dropNext(3);
  int received = 0;
  for (int tick = 0; tick < 10; ++tick) {
    ASSERT_EQ(station.send(out), hal::Status::kOk);
    received += robot.receive(in) == hal::Status::kOk;
  }
  EXPECT_EQ(received, 7);
}

class CountingStepper final : public sim::Stepper {
 public:
  hal::Nanoseconds stepSize() const override { return 250'000; }
  void step() override { ++steps; }
  int steps = 0;
};

TEST(SimClock, SleepingStepsTheSimulationAndNothingElseMovesTime) {
  CountingStepper stepper;
  sim::SimClock clock(stepper);
  EXPECT_EQ(clock.now(), 0);
  clock.sleepUntil(hal::kMillisecond);
  EXPECT_EQ(stepper.steps, 4);
  EXPECT_EQ(clock.now(), hal::kMillisecond);
  clock.sleepUntil(hal::kMillisecond / 2);  // in the past: no step
  EXPECT_EQ(stepper.steps, 4);
  clock.sleepUntil(3 * hal::kMillisecond);
  EXPECT_EQ(stepper.steps, 12);
}

}  // namespace
}  // namespace teleloco::exec
