// The paper's stack on the Panda model in a kinematic closed loop (the arm follows q̇* exactly).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/hqp/stack.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/panda.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/random_states.h"

namespace teleloco {
namespace {


/// A kinematic closed loop: the arm follows q̇* exactly.
struct Loop {
  Data data;
  VecN q;
  VecN qd = VecN::Zero();
  TaskStack stack;
  Loop(const VecN& q0, const StackSettings& s) : q(q0), stack(test::pandaModel(), s) {}

  const hqp::Result& step(const TipReference& ref) {
    updateModel(test::pandaModel(), data, q, qd);
    const hqp::Result& r = stack.update(data, ref, qd);
    qd = r.x;
    q += qd * 1e-3;
    return r;
  }
};

const VecN kReady = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();

TEST(TaskStack, TracksAReachablePoseWithinTheBox) {
  Loop loop(kReady, StackSettings::paperDefaults());
  updateModel(test::pandaModel(), loop.data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = loop.data.oMtip;
  ref.pose.p += Vec3(0.10, -0.08, -0.05);
  for (int i = 0; i < 3000; ++i) {
    const hqp::Result& r = loop.step(ref);
    ASSERT_EQ(r.status, hqp::Status::kOk) << "step " << i;
    const VelocityBox& box = loop.stack.box();
    ASSERT_TRUE(((r.x - box.lower).array() >= 0).all() && ((box.upper - r.x).array() >= 0).all());
  }
  updateModel(test::pandaModel(), loop.data, loop.q, VecN::Zero());
  EXPECT_LT((loop.data.oMtip.p - ref.pose.p).norm(), 1e-4);
  EXPECT_TRUE(((loop.q - test::pandaModel().q_min).array() >= 0).all() && ((test::pandaModel().q_max - loop.q).array() >= 0).all());
}

/// A seeded random walk of CLIK targets around the ready pose; returns the mean m(q).
double meanManipulabilityOfRandomWalk(bool manipulability, unsigned seed) {
  StackSettings s = StackSettings::paperDefaults();
  Loop loop(kReady, s);
  loop.stack.setEnabled(TaskKind::kManipulability, manipulability);
  updateModel(test::pandaModel(), loop.data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = loop.data.oMtip;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> step(0.0, 1.0);
  Vec3 velocity = Vec3::Zero();
  double sum = 0.0;
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    // A smooth random target: velocity with bounded random acceleration, leashed to the start.
    velocity += 1e-3 * (Vec3(step(rng), step(rng), step(rng)) * 0.5 - 0.5 * velocity);
    ref.pose.p += 1e-3 * velocity;
    ref.twist.head<3>() = velocity;
    const hqp::Result& r = loop.step(ref);
    EXPECT_NE(r.status, hqp::Status::kInvalidProblem);
    sum += loop.data.m;
  }
  return sum / steps;
}

TEST(TaskStack, TheManipulabilityTaskKeepsManipulabilityHigher) {
  double with_sum = 0.0;
  double without_sum = 0.0;
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const double with = meanManipulabilityOfRandomWalk(true, seed);
    const double without = meanManipulabilityOfRandomWalk(false, seed);
    EXPECT_GT(with, without) << "seed " << seed;
    std::printf("seed %u: mean m with %.5f, without %.5f (%+.1f %%)\n", seed, with, without,
                100.0 * (with / without - 1.0));
    with_sum += with;
    without_sum += without;
  }
  EXPECT_GT(with_sum, 1.03 * without_sum);
}

TEST(TaskStack, NearSingularTargetsGiveNoVelocitySpikes) {
  // Pull the tip straight up past the reach of the arm: it stretches into the q4 ≈ 0
  // singularity, with the target moving on along a line.
  Loop loop(kReady, StackSettings::paperDefaults());
  updateModel(test::pandaModel(), loop.data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = loop.data.oMtip;
  const StackSettings s = StackSettings::paperDefaults();
  VecN previous = VecN::Zero();
  double min_m = 1.0;
  for (int i = 0; i < 4000; ++i) {
    ref.pose.p.z() += 2e-4;  // 0.2 m/s upwards, 0.8 m in all
    ref.twist(2) = 0.2;
    const hqp::Result& r = loop.step(ref);
    ASSERT_NE(r.status, hqp::Status::kInvalidProblem);
    ASSERT_TRUE(r.x.allFinite());
    for (int j = 0; j < kDof; ++j) {
      ASSERT_LE(std::abs(r.x(j)), test::pandaModel().qd_max(j) * (1 + 1e-12));
      ASSERT_LE(std::abs(r.x(j) - previous(j)), s.qdd_max(j) * s.dt * (1 + 1e-9)) << "step " << i;
    }
    previous = r.x;
    min_m = std::min(min_m, loop.data.m);
  }
  EXPECT_LT(min_m, 0.03);  // it did get near the singularity
  EXPECT_TRUE(((loop.q - test::pandaModel().q_min).array() >= 0).all() && ((test::pandaModel().q_max - loop.q).array() >= 0).all());
}

TEST(TaskStack, TheBoxAndTheManipulabilityRowUseTheStepOfTheTick) {
  // Configured for 1 ms, ticking at 2 ms, joint 1 just below its upper limit and moving
  // towards it: the box is the 2 ms one, so q + q̇* Δt cannot pass q_max.
  const Model& model = test::pandaModel();
  const StackSettings s = StackSettings::paperDefaults();
  ASSERT_EQ(s.dt, 1e-3);
  TaskStack stack(model, s);
  VecN q = kReady;
  q(0) = model.q_max(0) - 1e-5;
  const VecN qd_previous = VecN::Constant(0.005);
  Data data;
  updateModel(model, data, q, qd_previous);
  TipReference ref;
  ref.pose = data.oMtip;
  const double dt = 2e-3;
  const hqp::Result& r = stack.update(data, ref, qd_previous, dt);
  ASSERT_EQ(r.status, hqp::Status::kOk);
  // Eq. 17 for joint 1 at Δt = 2 ms, by hand: position, braking (v Δt + v²/(2a) = d), velocity
  // and acceleration.
  const double d = model.q_max(0) - q(0);
  const double a = s.qdd_max(0);
  const double braking = -a * dt + std::sqrt(a * a * dt * dt + 2.0 * a * d);
  const double upper = std::min({d / dt, braking, model.qd_max(0), qd_previous(0) + a * dt});
  EXPECT_NEAR(stack.box().upper(0), upper, 1e-15);
  EXPECT_LE(q(0) + stack.box().upper(0) * dt, model.q_max(0));
  EXPECT_LE(q(0) + r.x(0) * dt, model.q_max(0));
  // Eq. 15's row, A = Δt ∇mᵀ scaled by sqrt(weight), after joint range's 7 rows of level 2.
  const hqp::Level& level2 = stack.problem().levels[1];
  ASSERT_EQ(level2.A.rows(), kDof + 1);
  const double w = std::sqrt(s.levels[1].tasks[1].weight);
  EXPECT_TRUE(level2.A.row(kDof).transpose().isApprox(w * dt * data.grad_m, 1e-12));
  // The nominal update is the one at settings.dt.
  TaskStack nominal(model, s);
  nominal.update(data, ref, qd_previous);
  const double upper_1ms = std::min({d / s.dt, -a * s.dt + std::sqrt(a * a * s.dt * s.dt + 2.0 * a * d),
                                     model.qd_max(0), qd_previous(0) + a * s.dt});
  EXPECT_NEAR(nominal.box().upper(0), upper_1ms, 1e-15);
  EXPECT_GT(q(0) + upper_1ms * dt, model.q_max(0));  // why the tick's Δt matters
}

TEST(TaskStack, ABadStepIsRejected) {
  TaskStack stack(test::pandaModel(), StackSettings::paperDefaults());
  Data data;
  updateModel(test::pandaModel(), data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = data.oMtip;
  for (const double dt : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const hqp::Result& r = stack.update(data, ref, VecN::Zero(), dt);
    EXPECT_EQ(r.status, hqp::Status::kInvalidProblem) << dt;
    EXPECT_EQ(r.x, VecN::Zero()) << dt;
  }
  EXPECT_EQ(stack.update(data, ref, VecN::Zero(), 1e-3).status, hqp::Status::kOk);
}

TEST(TaskStack, UpdatesWithoutAllocating) {
  Loop loop(kReady, StackSettings::paperDefaults());
  updateModel(test::pandaModel(), loop.data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = loop.data.oMtip;
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    ref.pose.p.x() = loop.data.oMtip.p.x() + 0.05 * std::sin(i * 1e-3);
    checksum += loop.step(ref).x(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco

namespace teleloco {
namespace {

TEST(TaskStack, TheDynamicManipulabilityVariantRaisesDynamicManipulability) {
  // Level 2 with eq. 16's task in place of eq. 15's, along the same random walk of targets.
  auto run = [](bool on) {
    StackSettings s = StackSettings::paperDefaults();
    s.levels[1].tasks[1] = {TaskKind::kDynamicManipulability, 1e3, 1.0, VecN::Zero()};
    EXPECT_EQ(validate(s, test::pandaModel()), "");
    Loop loop(kReady, s);
    loop.stack.setEnabled(TaskKind::kDynamicManipulability, on);
    updateModel(test::pandaModel(), loop.data, kReady, VecN::Zero());
    TipReference ref;
    ref.pose = loop.data.oMtip;
    double sum = 0.0;
    for (int i = 0; i < 3000; ++i) {
      ref.pose.p.y() = loop.data.oMtip.p.y() + 0.1 * std::sin(i * 2e-3);
      const hqp::Result& r = loop.step(ref);
      EXPECT_EQ(r.status, hqp::Status::kOk);
      sum += loop.data.m_dyn;
    }
    return sum / 3000;
  };
  const double with = run(true);
  const double without = run(false);
  std::printf("mean m_d with %.3f, without %.3f\n", with, without);
  EXPECT_GT(with, without);
}

}  // namespace
}  // namespace teleloco
