// The simulation's speed: the real-time factor of each experiment with each interface (target
// ≥ 20× on this machine kind), and the executive's own per-tick time, which is what the robot
// would spend of each 1 ms. Each run simulates a fixed 20 s of the experiment.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware/sim/sim_report.h"
#include "firmware/sim/sim_run.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

struct Row {
  std::string name;
  double rtf, tick_mean_us, tick_max_us, follower_mean_us, leader_mean_us;
};
std::vector<Row>& rows() {
  static std::vector<Row> r;
  return r;
}

void simulate(benchmark::State& state, simrun::Experiment experiment, exec::OperatorInterface interface) {
  simrun::SimOptions o;
  o.experiment = experiment;
  o.interface = interface;
  o.urdf = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
  o.stack_config = std::string(teleloco::test::sourceDir()) + "/config/follower_stack.yaml";
  o.out = (std::filesystem::temp_directory_path() / "teleloco_bench_sim").string();
  o.time_limit = 20.0;
  for (auto _ : state) {
    simrun::SimRun run(o);
    run.start();
    const simrun::SimSummary s = run.runToEnd();
    const auto& timing = run.executive().timing();
    const exec::LatencyHistogram& tick = run.executive().loopTiming().execution;
    const double rtf = s.sim_seconds / s.wall_seconds;
    state.counters["real_time_factor"] = rtf;
    state.counters["tick_mean_us"] = tick.meanMicroseconds();
    rows().push_back({std::string(simrun::toString(experiment)) + " / " + simrun::toString(interface),
                      rtf, tick.meanMicroseconds(), tick.maxMicroseconds(),
                      timing[3].meanMicroseconds(), run.stationExecutive().timing()[2].meanMicroseconds()});
  }
}

void BM_PathTrackingArm(benchmark::State& s) { simulate(s, simrun::Experiment::kPathTracking, exec::OperatorInterface::kArm); }
void BM_PathTrackingMouse(benchmark::State& s) { simulate(s, simrun::Experiment::kPathTracking, exec::OperatorInterface::kMouse); }
void BM_TargetSelectionArm(benchmark::State& s) { simulate(s, simrun::Experiment::kTargetSelection, exec::OperatorInterface::kArm); }
void BM_TargetSelectionMouse(benchmark::State& s) { simulate(s, simrun::Experiment::kTargetSelection, exec::OperatorInterface::kMouse); }
BENCHMARK(BM_PathTrackingArm)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_PathTrackingMouse)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_TargetSelectionArm)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_TargetSelectionMouse)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace teleloco

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  std::printf("\n%-32s %10s %14s %13s %17s %15s\n", "20 s simulated", "real-time", "tick mean us",
              "tick max us", "follower mean us", "leader mean us");
  for (const auto& r : teleloco::rows()) {
    std::printf("%-32s %9.1fx %14.2f %13.1f %17.2f %15.2f\n", r.name.c_str(), r.rtf, r.tick_mean_us,
                r.tick_max_us, r.follower_mean_us, r.leader_mean_us);
  }
  constexpr double kTargetFactor = 50.0;  // issue 13: both interfaces at least 50× real time
  for (const auto& r : teleloco::rows()) {
    std::printf("target: %s %.1fx real time >= %.0fx: %s\n", r.name.c_str(), r.rtf, kTargetFactor,
                r.rtf >= kTargetFactor ? "met" : "NOT met");
  }
  benchmark::Shutdown();
  return 0;
}
