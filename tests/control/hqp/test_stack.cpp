// The paper's stack on the Panda model: its configuration file, and its behaviour in a
// kinematic closed loop (the arm follows q̇* exactly).
#include <gtest/gtest.h>

#include <fstream>

#include "control/hqp/stack.h"
#include "control/hqp/stack_config.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/random_states.h"

namespace teleloco {
namespace {

const std::string kSource = TELELOCO_SOURCE_DIR;

const Model& panda() {
  static const Model model = loadUrdfModel(kSource + "/models/panda/panda.urdf");
  return model;
}

std::string shippedConfig() {
  std::ifstream in(kSource + "/config/follower_stack.yaml");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped configuration with `from` replaced by `to`; parsing must fail naming fragment.
void expectConfigError(const std::string& from, const std::string& to, const std::string& fragment) {
  std::string text = shippedConfig();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    parseStackSettings(text, "test.yaml", panda());
    FAIL() << "accepted: " << to;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(StackConfig, TheShippedFileIsThePaperStack) {
  const StackSettings s = loadStackSettings(kSource + "/config/follower_stack.yaml", panda());
  const StackSettings d = StackSettings::paperDefaults();
  ASSERT_EQ(s.level_count, d.level_count);
  for (int k = 0; k < d.level_count; ++k) {
    const auto l = static_cast<std::size_t>(k);
    ASSERT_EQ(s.levels[l].task_count, d.levels[l].task_count);
    EXPECT_EQ(s.levels[l].damping, d.levels[l].damping);
    for (int t = 0; t < d.levels[l].task_count; ++t) {
      const auto i = static_cast<std::size_t>(t);
      EXPECT_EQ(s.levels[l].tasks[i].kind, d.levels[l].tasks[i].kind);
      EXPECT_EQ(s.levels[l].tasks[i].weight, d.levels[l].tasks[i].weight);
      EXPECT_EQ(s.levels[l].tasks[i].gain, d.levels[l].tasks[i].gain);
    }
  }
  EXPECT_EQ(s.qdd_max, d.qdd_max);
  EXPECT_EQ(s.dt, d.dt);
  EXPECT_EQ(validate(d, panda()), "");
}

TEST(StackConfig, BadValuesAreNamed) {
  expectConfigError("dt: 0.001", "", "dt: missing");
  expectConfigError("dt: 0.001", "dt: fast", "dt: 'fast' is not a number");
  expectConfigError("dt: 0.001", "dt: 0.5", "dt must be in (0, 0.1]");
  expectConfigError("[15, 7.5, 10, 12.5, 15, 20, 20]", "[15, 7.5]", "qdd_max: expected a list of 7");
  expectConfigError("[15, 7.5, 10, 12.5, 15, 20, 20]", "[15, 7.5, 10, 12.5, 15, 20, -1]",
                    "qdd_max must be positive");
  expectConfigError("max_iterations: 64", "max_iterations: 0", "max_iterations must be in");
  expectConfigError("max_iterations: 64", "max_iteration: 64", "solver.max_iteration: unknown key");
  expectConfigError("{task: manipulability, weight: 1.0e7}", "{task: manipulability, weight: -1}",
                    "task manipulability: weight must be in (0, 1e12]");
  expectConfigError("{task: manipulability, weight: 1.0e7}", "{task: manipulabilty, weight: 1}",
                    "levels[1].tasks[1].task: unknown task 'manipulabilty'");
  expectConfigError("{task: regularisation, weight: 1.0}",
                    "{task: regularisation, weight: 1.0, gain: 2}",
                    "levels[2].tasks[0].gain: a regularisation task has no gain");
  expectConfigError("{task: clik_pose, gain: 20.0, weight: 1.0}", "{task: clik_pose, weight: 1.0}",
                    "levels[0].tasks[0].gain: missing");
  expectConfigError("{task: joint_range, gain: 1.0, weight: 1.0}",
                    "{task: posture, gain: 1.0, weight: 1.0, posture: [0, 0, 0, 0, 0, 0, 0]}",
                    "posture is outside the joint limits");
  expectConfigError("levels:", "levels: [", "not valid YAML");
  try {
    loadStackSettings("/nonexistent.yaml", panda());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.yaml: cannot open"), std::string::npos);
  }
}

/// A kinematic closed loop: the arm follows q̇* exactly.
struct Loop {
  Data data;
  VecN q;
  VecN qd = VecN::Zero();
  TaskStack stack;
  Loop(const VecN& q0, const StackSettings& s) : q(q0), stack(panda(), s) {}

  const hqp::Result& step(const TipReference& ref) {
    updateModel(panda(), data, q, qd);
    const hqp::Result& r = stack.update(data, ref, qd);
    qd = r.x;
    q += qd * 1e-3;
    return r;
  }
};

const VecN kReady = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();

TEST(TaskStack, TracksAReachablePoseWithinTheBox) {
  Loop loop(kReady, StackSettings::paperDefaults());
  updateModel(panda(), loop.data, kReady, VecN::Zero());
  TipReference ref;
  ref.pose = loop.data.oMtip;
  ref.pose.p += Vec3(0.10, -0.08, -0.05);
  for (int i = 0; i < 3000; ++i) {
    const hqp::Result& r = loop.step(ref);
    ASSERT_EQ(r.status, hqp::Status::kOk) << "step " << i;
    const VelocityBox& box = loop.stack.box();
    ASSERT_TRUE(((r.x - box.lower).array() >= 0).all() && ((box.upper - r.x).array() >= 0).all());
  }
  updateModel(panda(), loop.data, loop.q, VecN::Zero());
  EXPECT_LT((loop.data.oMtip.p - ref.pose.p).norm(), 1e-4);
  EXPECT_TRUE(((loop.q - panda().q_min).array() >= 0).all() && ((panda().q_max - loop.q).array() >= 0).all());
}

/// A seeded random walk of CLIK targets around the ready pose; returns the mean m(q).
double meanManipulabilityOfRandomWalk(bool manipulability, unsigned seed) {
  StackSettings s = StackSettings::paperDefaults();
  Loop loop(kReady, s);
  loop.stack.setEnabled(TaskKind::kManipulability, manipulability);
  updateModel(panda(), loop.data, kReady, VecN::Zero());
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
  updateModel(panda(), loop.data, kReady, VecN::Zero());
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
      ASSERT_LE(std::abs(r.x(j)), panda().qd_max(j) * (1 + 1e-12));
      ASSERT_LE(std::abs(r.x(j) - previous(j)), s.qdd_max(j) * s.dt * (1 + 1e-9)) << "step " << i;
    }
    previous = r.x;
    min_m = std::min(min_m, loop.data.m);
  }
  EXPECT_LT(min_m, 0.03);  // it did get near the singularity
  EXPECT_TRUE(((loop.q - panda().q_min).array() >= 0).all() && ((panda().q_max - loop.q).array() >= 0).all());
}

TEST(TaskStack, UpdatesWithoutAllocating) {
  Loop loop(kReady, StackSettings::paperDefaults());
  updateModel(panda(), loop.data, kReady, VecN::Zero());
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
    EXPECT_EQ(validate(s, panda()), "");
    Loop loop(kReady, s);
    loop.stack.setEnabled(TaskKind::kDynamicManipulability, on);
    updateModel(panda(), loop.data, kReady, VecN::Zero());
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
