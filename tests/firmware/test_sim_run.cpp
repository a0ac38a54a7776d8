// `teleloco sim` end to end, in-process: determinism, no allocation in the executive's tick over
// a whole experiment, and the paper's comparisons over several seeds (Sec. III, Tables I–II).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include "tests/firmware/sim_runs.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/source_dir.h"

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

// The experiment's own truth trace (teleloco world's world.csv and plots): 100 Hz over the whole
// run, nothing dropped, the same truth the robot's log carries at the same instants, and plots
// drawn from it.
TEST(SimRun, TheTruthTraceFollowsTheRunAndDrawsThePlots) {
  simrun::SimOptions options = simOptions(Experiment::kPathTracking, Interface::kMouse, true, 7, "trace");
  options.time_limit = 5.0;
  simrun::SimRun run(options);
  run.start();
  run.runToEnd();
  const simrun::TruthTrace& trace = run.experiment().truthTrace();
  EXPECT_EQ(trace.dropped(), 0u);
  ASSERT_NEAR(double(trace.samples().size()), 500.0, 2.0);
  {  // past its room (a second at 100 Hz, and 2 spare) a sample is counted, not kept
    simrun::TruthTrace short_trace(1.0);
    for (int k = 0; k < 105; ++k) short_trace.record({0.01 * k});
    EXPECT_EQ(short_trace.samples().size(), 102u);
    EXPECT_EQ(short_trace.dropped(), 3u);
  }
  const std::string csv = options.out + "/world.csv";
  ASSERT_EQ(trace.writeCsv(csv), "");
  const std::string log = readFile(run.logPath());
  const std::string world = readFile(csv);
  // world.csv's tip is the robot log's truth in the same 10 ms slot (within the few millimetres
  // the tip moves in the 8 ms between their samples).
  std::map<long long, double> log_tip;  // by the 10 ms slot (the two sample 8 ms apart)
  {
    std::istringstream in(log);
    std::string line, header;
    std::getline(in, header);
    std::size_t column = 0;
    {
      std::istringstream h(header);
      for (std::string name; std::getline(h, name, ',') && name != "truth_tip0";) ++column;
    }
    while (std::getline(in, line)) {
      std::istringstream l(line);
      std::string time, cell;
      std::getline(l, time, ',');
      for (std::size_t c = 1; c <= column && std::getline(l, cell, ','); ++c) {
      }
      log_tip[std::llround(std::stod(time) * 100.0)] = std::stod(cell);
    }
  }
  std::istringstream in(world);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time,truth_tip0,truth_tip1,truth_tip2,truth_base0,truth_base1,truth_base2,m");
  int matched = 0;
  for (int k = 0; k < 400 && std::getline(in, line); ++k) {
    std::istringstream l(line);
    std::string time, x;
    std::getline(l, time, ',');
    std::getline(l, x, ',');
    const auto it = log_tip.find(std::llround(std::stod(time) * 100.0));
    if (it == log_tip.end()) continue;
    EXPECT_NEAR(std::stod(x), it->second, 5e-3) << "at t = " << time;
    ++matched;
  }
  EXPECT_GT(matched, 100);
  ASSERT_EQ(simrun::drawPlots(options.out, "world.csv", Experiment::kPathTracking, run.layout(), false), "");
  for (const char* png : {"/tip_xy.png", "/tip_path.png", "/manipulability.png"}) {
    EXPECT_TRUE(std::filesystem::exists(options.out + png)) << png;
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

// The manipulability task moves the arm to a better posture and then leaves it there: no joint
// runs in a relay between its bounds. Eq. 15 as printed (no ascent_gain) fails this: on this
// trial joint 2 swung between 1.4 rad and its limit all through the draw, at up to 1.66 rad/s.
TEST(PathTracking, TheManipulabilityTaskSettlesTheArmInsteadOfRunningAJointInARelay) {
  simrun::SimOptions options = simOptions(Experiment::kPathTracking, Interface::kArm, true, 1, "relay");
  options.length.path_turns = 0.5;  // the HIL trial (docs/hil.md): parked at the table, half a turn
  options.length.approach_scale = 0.01;
  options.initial_mode = ControlMode::kManipulation;
  simrun::SimRun run(options);
  run.start();
  const simrun::SimSummary summary = run.runToEnd();
  const nlohmann::json metrics = nlohmann::json::parse(simrun::metricsJson(run, summary))["metrics"];
  EXPECT_TRUE(metrics["completed"].get<bool>());
  std::istringstream log(readFile(run.logPath()));
  std::string line;
  ASSERT_TRUE(std::getline(log, line));
  std::map<std::string, std::size_t> column;
  {
    std::istringstream header(line);
    for (std::string name; std::getline(header, name, ',');) column.emplace(name, column.size());
  }
  std::array<std::vector<double>, kDof> speeds;
  while (std::getline(log, line)) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(std::stod(f));
    if (row.at(column.at("time")) < 4.0) continue;  // the reconfiguration, 2–3 s into the draw
    for (int j = 0; j < kDof; ++j) {
      speeds[std::size_t(j)].push_back(std::abs(row.at(column.at("qd_star" + std::to_string(j)))));
    }
  }
  // The draw itself (1.8 cm/s on the circle) needs at most 0.37 rad/s of any joint.
  for (int j = 0; j < kDof; ++j) {
    const std::vector<double>& v = speeds[std::size_t(j)];
    ASSERT_GT(v.size(), 300u);
    EXPECT_LT(*std::max_element(v.begin(), v.end()), 0.5) << "joint " << j + 1 << ": max |q̇*| [rad/s]";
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
  o.stack_config = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";  // not YAML for the stack
  EXPECT_THROW(simrun::SimRun{o}, simrun::StartupError);
  EXPECT_FALSE(std::filesystem::exists(o.out + "/log.csv"));
}

}  // namespace
}  // namespace teleloco::test
