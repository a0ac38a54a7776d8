// `teleloco sim` end to end, in-process: determinism, no allocation in the executive's tick over
// a whole experiment, and the paper's comparisons over several seeds (Sec. III, Tables I–II).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/firmware/sim_runs.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::test {
namespace {

using simrun::Experiment;
using Interface = exec::OperatorInterface;

std::string readFile(const std::string& path) {
  std::string text;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    char buffer[65536];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) text.append(buffer, n);
    std::fclose(f);
  }
  return text;
}

std::string logOf(simrun::SimOptions options) {
  options.time_limit = 15.0;
  simrun::SimRun run(options);
  run.start();
  run.runToEnd();
  return readFile(run.logPath());
}

TEST(SimRun, TheSameSeedGivesAByteIdenticalLog) {
  for (Interface interface : {Interface::kArm, Interface::kMouse}) {
    const std::string a = logOf(simOptions(Experiment::kPathTracking, interface, true, 7, "det_a"));
    const std::string b = logOf(simOptions(Experiment::kPathTracking, interface, true, 7, "det_b"));
    const std::string c = logOf(simOptions(Experiment::kPathTracking, interface, true, 8, "det_c"));
    ASSERT_GT(a.size(), 100'000u);  // 15 s at 100 Hz
    EXPECT_TRUE(a == b) << "same seed, different logs";
    EXPECT_FALSE(a == c) << "the seed changes nothing";
  }
}

// The executive's tick allocates nothing after start-up, over a whole experiment (the physics
// and the operator, which run in the lockstep sleep, are outside the tick).
TEST(SimRun, TheTickAllocatesNothingOverAWholeExperiment) {
  for (Experiment experiment : {Experiment::kPathTracking, Experiment::kTargetSelection}) {
    for (Interface interface : {Interface::kArm, Interface::kMouse}) {
      simrun::SimOptions options = simOptions(experiment, interface, true, 3, "alloc");
      simrun::SimRun run(options);
      run.start();
      std::size_t allocations = 0;
      std::uint64_t ticks = 0;
      hal::Nanoseconds deadline = run.clock().now();
      const auto limit = std::uint64_t(simrun::defaultTimeLimit(experiment) * 1000.0);
      while (ticks < limit && !run.finished()) {
        {
          AllocationGuard guard;
          run.tick();  // the station's tick and the robot's
          allocations += guard.count();
        }
        ++ticks;
        deadline += hal::kMillisecond;
        run.idle();
        run.clock().sleepUntil(deadline);
      }
      EXPECT_EQ(allocations, 0u) << simrun::toString(experiment) << " / " << simrun::toString(interface);
      EXPECT_GT(ticks, 30'000u);
      EXPECT_EQ(run.robot().faultsSeen(), 0u);
    }
  }
}

constexpr std::uint64_t kSeeds[] = {1, 2, 3};

// One test, so that ctest's one-process-per-test runs each of the nine experiments once.
TEST(PathTracking, CompletesAndTheArmBeatsTheMouseAndEq15RaisesManipulability) {
  for (std::uint64_t seed : kSeeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    for (Interface interface : {Interface::kArm, Interface::kMouse}) {
      const nlohmann::json& j = cachedRun(Experiment::kPathTracking, interface, true, seed);
      const nlohmann::json& m = j["metrics"];
      EXPECT_TRUE(m["completed"].get<bool>()) << j.dump();
      EXPECT_NEAR(m["turns"].get<double>(), 5.0, 0.05);
      EXPECT_EQ(j["faults"].get<int>(), 0);
      EXPECT_EQ(j["dropped_records"].get<int>(), 0);
    }
    // Table II: the arm tracks more accurately and finishes sooner than the 3D mouse ...
    const nlohmann::json& arm = cachedRun(Experiment::kPathTracking, Interface::kArm, true, seed)["metrics"];
    const nlohmann::json& mouse = cachedRun(Experiment::kPathTracking, Interface::kMouse, true, seed)["metrics"];
    EXPECT_LT(arm["e_rms"].get<double>(), mouse["e_rms"].get<double>());
    EXPECT_LT(arm["t_task"].get<double>(), mouse["t_task"].get<double>());
    // ... and the manipulability task (eq. 15) raises the mean manipulability.
    const nlohmann::json& off = cachedRun(Experiment::kPathTracking, Interface::kArm, false, seed)["metrics"];
    EXPECT_TRUE(off["completed"].get<bool>());
    EXPECT_GT(arm["mu_m"].get<double>(), off["mu_m"].get<double>());
  }
}

TEST(TargetSelection, CompletesTheMinuteWithBothInterfaces) {
  for (Interface interface : {Interface::kArm, Interface::kMouse}) {
    const nlohmann::json& j = cachedRun(Experiment::kTargetSelection, interface, true, 1);
    EXPECT_TRUE(j["metrics"]["completed"].get<bool>()) << j.dump();
    EXPECT_GT(j["metrics"]["touches"].get<int>(), 0);
    EXPECT_EQ(j["faults"].get<int>(), 0);
  }
}

// The same executive on a real-time clock: paced to the wall clock, a run cannot be faster
// than real time (absolute deadlines), and it still completes its ticks.
TEST(SimRun, PacedToTheWallClockTheSameCodeRunsInRealTime) {
  simrun::SimOptions o = simOptions(Experiment::kTargetSelection, Interface::kMouse, true, 1, "paced");
  o.realtime = true;
  o.time_limit = 0.3;
  simrun::SimRun run(o);
  run.start();
  const simrun::SimSummary s = run.runToEnd();
  EXPECT_NEAR(s.sim_seconds, 0.3, 1e-9);
  EXPECT_GE(s.wall_seconds, 0.299);
  EXPECT_EQ(s.ticks, 301u);  // at 0, 1, …, 300 ms
  EXPECT_EQ(run.robot().faultsSeen(), 0u);
}

TEST(SimRun, BadStartUpInputIsAClearErrorBeforeAnythingRuns) {
  simrun::SimOptions o = simOptions(Experiment::kPathTracking, Interface::kArm, true, 1, "bad");
  o.urdf = "/nonexistent/panda.urdf";
  try {
    simrun::SimRun run(o);
    FAIL() << "no error";
  } catch (const simrun::StartupError& e) {
    EXPECT_EQ(e.exitCode(), 2);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/panda.urdf"), std::string::npos);
  }
  o = simOptions(Experiment::kPathTracking, Interface::kArm, true, 1, "bad");
  o.stack_config = std::string(TELELOCO_SOURCE_DIR) + "/models/panda/panda.urdf";  // not YAML for the stack
  EXPECT_THROW(simrun::SimRun{o}, simrun::StartupError);
  EXPECT_FALSE(std::filesystem::exists(o.out + "/log.csv"));
}

}  // namespace
}  // namespace teleloco::test
