// One full tick of the follower's HQP: the eq. 17 box, the paper's three-level stack built from
// the model, and the strict-priority solve — on recorded 1 kHz closed-loop trajectories of the
// Panda in four regimes (nominal, bounds active, near a joint limit, near a singularity), each
// solved in order with warm start as the controller does. The model update that precedes it is
// bench_model's figure and is not included.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "control/hqp/stack.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/panda.h"
#include "tests/bench/latency_stats.h"

namespace teleloco {
namespace {

struct Tick {
  std::unique_ptr<Data> data;
  TipReference reference;
  VecN qd_previous;
};

/// Records `ticks` of a kinematic closed loop (the arm follows q̇*) from q0 with a tip target
/// that moves at `velocity` [m/s] from an `offset` [m].
std::vector<Tick> record(const VecN& q0, const Vec3& offset, const Vec3& velocity, int ticks) {
  const StackSettings settings = StackSettings::paperDefaults();
  TaskStack stack(test::pandaModel(), settings);
  Data data;
  VecN q = q0;
  VecN qd = VecN::Zero();
  updateModel(test::pandaModel(), data, q, qd);
  TipReference ref;
  ref.pose = data.oMtip;
  ref.pose.p += offset;
  ref.twist.head<3>() = velocity;
  std::vector<Tick> out;
  for (int i = 0; i < ticks; ++i) {
    ref.pose.p += 1e-3 * velocity;
    updateModel(test::pandaModel(), data, q, qd);
    out.push_back({std::make_unique<Data>(data), ref, qd});
    qd = stack.update(data, ref, qd).x;
    q += 1e-3 * qd;
  }
  return out;
}

const std::vector<Tick>& scenario(int which) {
  static const std::vector<std::vector<Tick>> all = [] {
    const VecN ready = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
    VecN near_limit = ready;
    near_limit(3) = -0.25;  // elbow 0.18 rad from its upper limit, pushed towards it
    std::vector<std::vector<Tick>> s;
    s.push_back(record(ready, Vec3(0.02, 0.01, 0.0), Vec3(0.05, -0.03, 0.02), 2000));
    s.push_back(record(ready, Vec3(0.3, -0.3, 0.2), Vec3(0.0, 0.0, 0.0), 2000));
    s.push_back(record(near_limit, Vec3(0.0, 0.0, 0.15), Vec3(0.0, 0.0, 0.1), 2000));
    s.push_back(record(ready, Vec3(0.0, 0.0, 0.3), Vec3(0.0, 0.0, 0.3), 2000));
    return s;
  }();
  return all[static_cast<std::size_t>(which)];
}

const char* const kNames[] = {"HQP tick: nominal", "HQP tick: bounds active",
                              "HQP tick: near joint limit", "HQP tick: near singularity"};

void BM_HqpTick(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const std::vector<Tick>& ticks = scenario(which);
  auto stack = std::make_unique<TaskStack>(test::pandaModel(), StackSettings::paperDefaults());
  std::size_t i = 0;
  int worst_iterations = 0;
  bench::timeEachCall(state, kNames[which], [&] {
    const Tick& t = ticks[i];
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

int main(int argc, char** argv) { return teleloco::bench::runBenchmarks(argc, argv); }
