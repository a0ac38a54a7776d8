// The follower arm's whole chain (HQP → q_d → joint impedance) against a rigid-body plant: the
// model's own dynamics, H q̈ = τ − g − C q̇ − d q̇, integrated at the tick (semi-implicit Euler).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "control/follower/follower_arm.h"
#include "control/model/update.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/panda.h"

namespace teleloco {
namespace {

const VecN kReady = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
const VecN kSimStart = (VecN() << 0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785).finished();

/// The arm under torque control (a test blocks it by not stepping it).
struct Plant {
  const Model& model = test::pandaModel();
  Data data;
  VecN q;
  VecN qd = VecN::Zero();
  explicit Plant(const VecN& q0) : q(q0) { updateModel(model, data, q, qd); }

  void step(const VecN& tau, double dt) {
    const VecN qdd = data.Hinv * (tau - data.g - data.c - model.damping.cwiseProduct(qd));
    qd += qdd * dt;
    q += qd * dt;
    updateModel(model, data, q, qd);
  }
};

struct Lag {
  VecN max = VecN::Zero();  ///< max |q_d − q| per joint [rad]
  VecN peak = VecN::Zero();  ///< max |q̇| / q̇max
};

std::string format(const VecN& v) {
  char text[128];
  std::snprintf(text, sizeof text, "%.4f %.4f %.4f %.4f %.4f %.4f %.4f", v(0), v(1), v(2), v(3),
                v(4), v(5), v(6));
  return text;
}

/// Runs the chain for `ticks` towards a reference the callback sets each tick.
template <typename Reference>
Lag run(Plant& plant, FollowerArm& arm, int ticks, double dt, Reference reference) {
  Lag lag;
  TipReference ref;
  ref.pose = plant.data.oMtip;
  for (int i = 0; i < ticks; ++i) {
    reference(i, ref);
    const VecN tau = arm.update(plant.data, ref, false, dt);
    EXPECT_EQ(arm.fault(), FollowerFault::kNone) << "tick " << i;
    EXPECT_EQ(arm.referenceBounded(), 0) << "tick " << i;
    lag.max = lag.max.cwiseMax((arm.jointReference() - plant.q).cwiseAbs());
    plant.step(tau, dt);
    lag.peak = lag.peak.cwiseMax(plant.qd.cwiseAbs().cwiseQuotient(plant.model.qd_max));
  }
  return lag;
}

TEST(FollowerArm, ABlockedArmDoesNotWindUpItsReference) {
  // The arm is held (contact, a joint that cannot follow) while the CLIK keeps asking for
  // motion towards a target 0.3 m away, for 5 s; then it is let go.
  Plant plant(kReady);
  const JointImpedanceSettings impedance;
  const StackSettings stack = StackSettings::paperDefaults();
  const VecN& lag = impedance.max_joint_lag;
  FollowerArm arm(plant.model, stack, impedance);
  arm.reset(plant.q, plant.data.g);
  TipReference ref;
  ref.pose = plant.data.oMtip;
  ref.pose.p += Vec3(0.2, -0.15, -0.15);
  VecN qd_d_previous = VecN::Zero();
  for (int i = 0; i < 5000; ++i) {
    arm.update(plant.data, ref, false, 1e-3);
    ASSERT_EQ(arm.fault(), FollowerFault::kNone);
    const VecN error = (arm.jointReference() - plant.q).cwiseAbs();
    for (int j = 0; j < kDof; ++j) {
      ASSERT_LE(error(j), lag(j) * (1 + 1e-12)) << "joint " << j << ", tick " << i;
    }
    // Nor does q̇*: the HQP's acceleration bound starts from the reference velocity realised.
    const VecN step = (arm.velocityCommand() - qd_d_previous).cwiseAbs();
    ASSERT_TRUE((step.array() <= stack.qdd_max.array() * 1e-3 * (1 + 1e-9) + 1e-12).all())
        << "tick " << i << ": " << step.transpose();
    qd_d_previous = arm.jointReferenceVelocity();
    // Past the rate-limited transient of the first half second, the impedance asks for no
    // more than the spring at the lag plus the damping at q̇_d.
    const VecN asked = (arm.torque() - plant.data.g - plant.data.c).cwiseAbs();
    const VecN bound = impedance.stiffness.cwiseProduct(lag) +
                       impedance.damping.cwiseProduct(arm.jointReferenceVelocity().cwiseAbs());
    if (i >= 500) {
      ASSERT_TRUE((asked.array() <= bound.array() + 1e-9).all())
          << "tick " << i << ": " << asked.transpose() << " vs " << bound.transpose();
    }
  }
  EXPECT_GT(arm.velocityCommand().cwiseAbs().maxCoeff(), 0.005);  // it still asks for motion
  EXPECT_GT(arm.referenceBounded(), 0);
  EXPECT_GT(arm.referenceBoundedTicks(), 4000u);
  // Let go: no snap back at the effort limits (without the bound the torques sit there and the
  // joints reach ~10 q̇max); the arm moves on to its target about as fast as in a free reach.
  VecN peak = VecN::Zero();
  for (int i = 0; i < 4000; ++i) {
    const VecN tau = arm.update(plant.data, ref, false, 1e-3);
    ASSERT_EQ(arm.fault(), FollowerFault::kNone);
    ASSERT_TRUE(((arm.jointReference() - plant.q).cwiseAbs().array() <= lag.array() * (1 + 1e-12)).all());
    plant.step(tau, 1e-3);
    peak = peak.cwiseMax(plant.qd.cwiseAbs().cwiseQuotient(plant.model.qd_max));
  }
  EXPECT_TRUE((peak.array() < 1.5).all()) << "peak |q̇| / q̇max " << peak.transpose();
  // (A free reach to this target settles to within a few mm too: the manipulability task keeps
  // the arm moving in the CLIK's nullspace.)
  EXPECT_LT((plant.data.oMtip.p - ref.pose.p).norm(), 5e-3);
}

/// A step to a target 0.1 m away, and a 0.15 m circle at 0.3 m/s from the simulated
/// experiments' start pose.
void reach(Plant& plant, FollowerArm& arm, double distance, Lag& lag) {
  const Vec3 goal = plant.data.oMtip.p + Vec3(distance, -0.8 * distance, -0.5 * distance);
  lag = run(plant, arm, 3000, 1e-3, [&](int, TipReference& r) { r.pose.p = goal; });
  EXPECT_LT((plant.data.oMtip.p - goal).norm(), 1e-3);
}
void circle(Plant& plant, FollowerArm& arm, Lag& lag) {
  const Vec3 centre = plant.data.oMtip.p;
  const double radius = 0.15;
  const double w = 0.3 / radius;
  lag = run(plant, arm, 10000, 1e-3, [&](int i, TipReference& r) {
    const double t = i * 1e-3;
    const double ramp = std::min(1.0, t / 2.0);
    r.pose.p = centre + ramp * radius * Vec3(std::cos(w * t) - 1.0, std::sin(w * t), 0.0);
    r.twist.head<3>() = ramp * radius * w * Vec3(-std::sin(w * t), std::cos(w * t), 0.0);
  });
}

TEST(FollowerArm, ANormallyTrackingArmNeverMeetsTheLagBound) {
  // The same motions with the default bound and with none: identical, bit for bit, and the
  // largest lag is well inside the bound.
  const JointImpedanceSettings bounded;
  JointImpedanceSettings unbounded;
  unbounded.max_joint_lag = VecN::Constant(1e9);
  for (int motion = 0; motion < 2; ++motion) {
    Lag lag[2];
    VecN q_end[2];
    for (int k = 0; k < 2; ++k) {
      Plant plant(motion == 1 ? kSimStart : kReady);
      FollowerArm arm(plant.model, StackSettings::paperDefaults(), k == 0 ? bounded : unbounded);
      arm.reset(plant.q, plant.data.g);
      if (motion == 0) {
        reach(plant, arm, 0.1, lag[k]);
      } else {
        circle(plant, arm, lag[k]);
      }
      EXPECT_EQ(arm.referenceBoundedTicks(), 0u) << "motion " << motion;
      q_end[k] = plant.q;
    }
    EXPECT_EQ(q_end[0], q_end[1]) << "motion " << motion;
    EXPECT_TRUE((lag[0].max.array() < 0.5 * bounded.max_joint_lag.array()).all())
        << "motion " << motion << ": max |q_d - q| = " << lag[0].max.transpose();
    std::printf("motion %d: max |q_d - q| = [%s] rad\n", motion, format(lag[0].max).c_str());
    std::printf("motion %d: peak |q̇|/q̇max = [%s]\n", motion, format(lag[0].peak).c_str());
  }
}

TEST(FollowerArm, TheStepOfTheTickKeepsTheReferenceInsideThePositionLimit) {
  // Configured for 1 ms, ticking at 2 ms: joint 1 is 10 µrad below its upper limit and a
  // posture task pulls it onto the limit as hard as it may.
  const Model& model = test::pandaModel();
  StackSettings stack;
  stack.level_count = 1;
  stack.levels[0].task_count = 1;
  VecN q = kReady;
  q(0) = model.q_max(0) - 1e-5;
  VecN target = q;
  target(0) = model.q_max(0);
  stack.levels[0].tasks[0] = {TaskKind::kPosture, 1.0, 1e4, target};
  ASSERT_EQ(validate(stack, model), "");
  ASSERT_EQ(stack.dt, 1e-3);
  FollowerArm arm(model, stack, JointImpedanceSettings{});
  Data data;
  updateModel(model, data, q, VecN::Zero());
  arm.reset(q, data.g);
  const double dt = 2e-3;
  for (int i = 0; i < 100; ++i) {
    arm.update(data, TipReference{}, false, dt);
    ASSERT_EQ(arm.fault(), FollowerFault::kNone);
    const VecN& qd = arm.velocityCommand();
    ASSERT_GE(qd(0), 0.0);
    q += qd * dt;  // the arm follows q̇* exactly over the tick
    ASSERT_LE(q(0), model.q_max(0)) << "tick " << i << ": q̇* = " << qd(0) << " rad/s";
    updateModel(model, data, q, qd);
  }
}

// The follower computes only the model parts its stack reads (FollowerArm::modelParts): the
// torques must be the same, to the bit, as from the full update, with the paper's stack (no
// inertia, no operational space) and with eq. 16's task (the inertia and m_d).
TEST(FollowerArm, ItsModelPartsGiveTheTorquesOfTheFullUpdate) {
  StackSettings with_dynamic = StackSettings::paperDefaults();
  with_dynamic.levels[1].tasks[1] = {TaskKind::kDynamicManipulability, 1e3, 1.0, VecN::Zero()};
  for (const bool dynamic : {false, true}) {
    const StackSettings stack = dynamic ? with_dynamic : StackSettings::paperDefaults();
    Plant plant(kReady);
    FollowerArm full(plant.model, stack, JointImpedanceSettings{});
    FollowerArm partial(plant.model, stack, JointImpedanceSettings{});
    const ModelParts parts = partial.modelParts();
    EXPECT_FALSE(parts.operational_space);
    EXPECT_EQ(parts.dynamic_manipulability, dynamic);
    EXPECT_EQ(parts.inertia, dynamic);
    Data data;  // updated with the follower's parts only, from a blank workspace
    updateModel(plant.model, data, plant.q, plant.qd, parts);
    full.reset(plant.q, plant.data.g);
    partial.reset(data.q, data.g);
    TipReference ref;
    ref.pose = plant.data.oMtip;
    for (int i = 0; i < 2000; ++i) {
      ref.pose.p.y() = plant.data.oMtip.p.y() + 0.1 * std::sin(i * 2e-3);
      const VecN tau = full.update(plant.data, ref, false, 1e-3);
      const VecN& tau_partial = partial.update(data, ref, false, 1e-3);
      ASSERT_EQ(tau, tau_partial) << "tick " << i;
      plant.step(tau, 1e-3);
      updateModel(plant.model, data, plant.q, plant.qd, parts);
    }
  }
}

TEST(FollowerArm, UpdatesWithoutAllocating) {
  Plant plant(kReady);
  FollowerArm arm(plant.model, StackSettings::paperDefaults(), JointImpedanceSettings{});
  arm.reset(plant.q, plant.data.g);
  TipReference ref;
  ref.pose = plant.data.oMtip;
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 5000; ++i) {
    ref.pose.p.x() = plant.data.oMtip.p.x() + 0.05 * std::sin(i * 1e-3);
    // Every other second blocked (the lag bound acts), then free.
    const VecN& tau = arm.update(plant.data, ref, i % 1000 == 999, 1e-3);
    checksum += tau(0) + arm.referenceBounded();
    if ((i / 1000) % 2 == 0) plant.step(tau, 1e-3);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
