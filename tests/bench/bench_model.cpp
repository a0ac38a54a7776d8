// The full per-tick model update (FK, J, J̇q̇, g, C q̇, H, H⁻¹, Λ, N, m, ∇m), teleloco against
// KDL doing the same work, on the same seeded set of states, in the same run; and the follower's
// own per-tick set (what the shipped stack reads: FollowerArm::modelParts).
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <memory>

#include "control/hqp/stack.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/panda.h"
#include "tests/bench/latency_stats.h"
#include "tests/support/kdl_reference.h"
#include "tests/support/random_states.h"

namespace teleloco {
namespace {

constexpr int kStates = 1024;

struct States {
  std::vector<VecN> q, qd;
};

const States& states(const Model& model) {
  static const States s = [&] {
    States out;
    test::RandomStates random(model, 1);
    for (int i = 0; i < kStates; ++i) {
      out.q.push_back(random.q());
      out.qd.push_back(random.qd());
    }
    return out;
  }();
  return s;
}

void BM_TelelocoFullUpdate(benchmark::State& state) {
  const Model& model = test::pandaModel();
  const States& s = states(model);
  auto data = std::make_unique<Data>();
  std::size_t i = 0;
  bench::timeEachCall(state, "teleloco full update", [&] {
    updateModel(model, *data, s.q[i], s.qd[i]);
    benchmark::DoNotOptimize(data->grad_m);
    benchmark::DoNotOptimize(data->N);
    i = (i + 1) % kStates;
  });
}
BENCHMARK(BM_TelelocoFullUpdate)->MinTime(1.0);

void BM_FollowerUpdate(benchmark::State& state) {
  const Model& model = test::pandaModel();
  const States& s = states(model);
  const ModelParts parts = TaskStack(model, StackSettings::paperDefaults()).modelParts();
  auto data = std::make_unique<Data>();
  std::size_t i = 0;
  bench::timeEachCall(state, "teleloco follower's set", [&] {
    updateModel(model, *data, s.q[i], s.qd[i], parts);
    benchmark::DoNotOptimize(data->grad_m);
    benchmark::DoNotOptimize(data->c);
    i = (i + 1) % kStates;
  });
}
BENCHMARK(BM_FollowerUpdate)->MinTime(1.0);

/// What a KDL user writes for the same update: KDL's solvers for FK, J, J̇q̇, g, C q̇ and H, and
/// Eigen for H⁻¹, Λ, N, m and ∇m (∂J/∂q_k from KDL's Jacobian columns in closed form, the
/// cheapest route KDL offers).
struct KdlFullUpdate {
  test::KdlReference kdl{test::pandaUrdfPath(), "panda_link0", "panda_link8", Vec3(0, 0, -9.81)};
  test::KdlResult r;
  MatN Hinv;
  Mat6 Lambda;
  MatN N;
  double m = 0.0;
  VecN grad_m;

  void run(const VecN& q, const VecN& qd) {
    kdl.compute(q, qd, r);
    const Eigen::LLT<MatN> H_llt(r.H);
    Hinv = H_llt.solve(MatN::Identity());
    const Jacobian JHinv = r.J * Hinv;
    Lambda = Eigen::LLT<Mat6>(JHinv * r.J.transpose()).solve(Mat6::Identity());
    N = MatN::Identity() - r.J.transpose() * Lambda * JHinv;
    const Eigen::LLT<Mat6> jjt(r.J * r.J.transpose());
    m = jjt.matrixLLT().diagonal().prod();
    const Jacobian W = jjt.solve(r.J);
    for (int k = 0; k < kDof; ++k) {
      Jacobian dJ;
      const Vec3 z_k = r.J.col(k).tail<3>();
      for (int i = 0; i < kDof; ++i) {
        if (i >= k) {
          dJ.col(i).head<3>() = z_k.cross(Vec3(r.J.col(i).head<3>()));
          dJ.col(i).tail<3>() = z_k.cross(Vec3(r.J.col(i).tail<3>()));
        } else {
          dJ.col(i).head<3>() = Vec3(r.J.col(i).tail<3>()).cross(Vec3(r.J.col(k).head<3>()));
          dJ.col(i).tail<3>().setZero();
        }
      }
      grad_m(k) = m * W.cwiseProduct(dJ).sum();
    }
  }
};

void BM_KdlFullUpdate(benchmark::State& state) {
  const States& s = states(test::pandaModel());
  auto kdl = std::make_unique<KdlFullUpdate>();
  std::size_t i = 0;
  bench::timeEachCall(state, "KDL full update", [&] {
    kdl->run(s.q[i], s.qd[i]);
    benchmark::DoNotOptimize(kdl->grad_m);
    benchmark::DoNotOptimize(kdl->N);
    i = (i + 1) % kStates;
  });
}
BENCHMARK(BM_KdlFullUpdate)->MinTime(1.0);

}  // namespace
}  // namespace teleloco

int main(int argc, char** argv) {
  const int status = teleloco::bench::runBenchmarks(argc, argv);
  if (status != 0) return status;
  teleloco::bench::printRatio("full model update, KDL / teleloco", "KDL full update",
                              "teleloco full update");
  teleloco::bench::printLatencyTarget("teleloco full update", "median",
                                      &teleloco::bench::LatencySummary::median_ns, 1.5);
  teleloco::bench::printRatioTarget("KDL full update", "teleloco full update", 6.0);
  teleloco::bench::printRatio("follower's set against KDL's full update", "KDL full update",
                              "teleloco follower's set");
  return 0;
}
