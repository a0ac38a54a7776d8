// One full tick of the follower's HQP: the eq. 17 box, the paper's three-level stack built from
// the model, and the strict-priority solve — on the recorded 1 kHz closed-loop trajectories of
// tests/support/hqp_scenarios.h (nominal, bounds active, near a joint limit, near a
// singularity), each solved in order with warm start as the controller does. The model update
// that precedes it is bench_model's figure and is not included.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "control/hqp/stack.h"
#include "tests/bench/latency_stats.h"
#include "tests/support/hqp_scenarios.h"
#include "tests/support/panda.h"

namespace teleloco {
namespace {

void BM_HqpTick(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const std::vector<test::HqpTick>& ticks = test::hqpScenario(which);
  auto stack = std::make_unique<TaskStack>(test::pandaModel(), StackSettings::paperDefaults());
  std::size_t i = 0;
  int worst_iterations = 0;
  bench::timeEachCall(state, std::string("HQP tick: ") + test::hqpScenarioName(which), [&] {
    const test::HqpTick& t = ticks[i];
    const hqp::Result& r = stack->update(*t.data, t.reference, t.qd_previous);
    benchmark::DoNotOptimize(r.x);
    worst_iterations = std::max(worst_iterations, r.iterations);
    if (++i == ticks.size()) i = 0;
  });
  state.counters["max_iterations"] = worst_iterations;
}
BENCHMARK(BM_HqpTick)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->MinTime(1.0);

}  // namespace
}  // namespace teleloco

int main(int argc, char** argv) {
  const int status = teleloco::bench::runBenchmarks(argc, argv);
  if (status != 0) return status;
  for (int which = 0; which < 4; ++which) {
    const std::string name = std::string("HQP tick: ") + teleloco::test::hqpScenarioName(which);
    teleloco::bench::printLatencyTarget(name, "median", &teleloco::bench::LatencySummary::median_ns, 1.5);
    teleloco::bench::printLatencyTarget(name, "p99", &teleloco::bench::LatencySummary::p99_ns, 3.0);
  }
  return 0;
}
