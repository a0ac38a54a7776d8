#include "tests/support/hqp_scenarios.h"

#include "control/model/update.h"
#include "tests/support/panda.h"

namespace teleloco::test {
namespace {

/// Records `ticks` of a kinematic closed loop (the arm follows q̇*) from q0 with a tip target
/// that moves at `velocity` [m/s] from an `offset` [m].
std::vector<HqpTick> record(const VecN& q0, const Vec3& offset, const Vec3& velocity, int ticks) {
  TaskStack stack(pandaModel(), StackSettings::paperDefaults());
  Data data;
  VecN q = q0;
  VecN qd = VecN::Zero();
  updateModel(pandaModel(), data, q, qd);
  TipReference ref;
  ref.pose = data.oMtip;
  ref.pose.p += offset;
  ref.twist.head<3>() = velocity;
  std::vector<HqpTick> out;
  for (int i = 0; i < ticks; ++i) {
    ref.pose.p += 1e-3 * velocity;
    updateModel(pandaModel(), data, q, qd);
    out.push_back({std::make_unique<Data>(data), ref, qd});
    qd = stack.update(data, ref, qd).x;
    q += 1e-3 * qd;
  }
  return out;
}

}  // namespace

const char* hqpScenarioName(int which) {
  static const char* const kNames[kHqpScenarios] = {"nominal", "bounds active",
                                                    "near joint limit", "near singularity"};
  return kNames[which];
}

const std::vector<HqpTick>& hqpScenario(int which) {
  static const std::vector<std::vector<HqpTick>> all = [] {
    const VecN ready = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
    VecN near_limit = ready;
    near_limit(3) = -0.25;  // elbow 0.18 rad from its upper limit, pushed towards it
    std::vector<std::vector<HqpTick>> s;
    s.push_back(record(ready, Vec3(0.02, 0.01, 0.0), Vec3(0.05, -0.03, 0.02), kHqpScenarioTicks));
    s.push_back(record(ready, Vec3(0.3, -0.3, 0.2), Vec3(0.0, 0.0, 0.0), kHqpScenarioTicks));
    s.push_back(record(near_limit, Vec3(0.0, 0.0, 0.15), Vec3(0.0, 0.0, 0.1), kHqpScenarioTicks));
    s.push_back(record(ready, Vec3(0.0, 0.0, 0.3), Vec3(0.0, 0.0, 0.3), kHqpScenarioTicks));
    return s;
  }();
  return all[static_cast<std::size_t>(which)];
}

}  // namespace teleloco::test
