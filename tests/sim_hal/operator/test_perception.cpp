#include <gtest/gtest.h>

#include "sim_hal/operator/operator_core.h"
#include "sim_hal/operator/perception.h"

namespace teleloco::sim {
namespace {

WorldTruth truthAt(double t) {
  WorldTruth truth;
  truth.time = t;
  truth.follower_tip.p = Vec3(t, 2.0 * t, -t);
  truth.base_pose = Vec3(0.5 * t, 0.0, 0.1 * t);
  truth.handle.p = Vec3(0.0, t, 0.0);
  return truth;
}

TEST(DelayedPerception, SeesTheTruthOfOneDelayAgo) {
  DelayedPerception perception(0.2);
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    perception.push(truthAt(t));
    const WorldTruth& seen = perception.perceived(t);
    const double expected = std::max(t - 0.2, 0.0);
    ASSERT_NEAR(seen.time, expected, 1e-9) << "at t = " << t;
    ASSERT_NEAR(seen.follower_tip.p.y(), 2.0 * expected, 1e-9);
    ASSERT_NEAR(seen.base_pose.x(), 0.5 * expected, 1e-9);
  }
}

TEST(DelayedPerception, NoiselessLookIsTheDelayedTruth) {
  DelayedPerception perception(0.2);
  HumanNoise noise(3, 9.0, 0.0);
  for (int k = 0; k <= 1000; ++k) perception.push(truthAt(k * 1e-3));
  const Percept percept = perception.look(1.0, noise, 0.0, 0.0);
  EXPECT_NEAR(percept.time, 0.8, 1e-9);
  EXPECT_LT((percept.tip - truthAt(0.8).follower_tip.p).norm(), 1e-12);
  EXPECT_LT((percept.base - truthAt(0.8).base_pose).norm(), 1e-12);
  // With noise the look scatters around it.
  const Percept noisy = perception.look(1.0, noise, 0.01, 0.0);
  EXPECT_GT((noisy.tip - truthAt(0.8).follower_tip.p).norm(), 1e-6);
  EXPECT_LT((noisy.tip - truthAt(0.8).follower_tip.p).norm(), 0.1);
}

TEST(OperatorCore, PerceptIsTheTruthOfTheReactionDelayAgo) {
  OperatorSettings settings;
  settings.perception_noise = 0.0;
  settings.perception_noise_yaw = 0.0;
  OperatorCore core(InterfaceKind::kMouse, settings, DeviceKnowledge{}, pathTrackingLayout());
  int looks = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 1e-3;
    const WorldTruth truth = truthAt(t);
    if (core.perceive(truth)) {
      ++looks;
      const double expected = std::max(t - 0.2, 0.0);
      ASSERT_NEAR(core.percept().time, expected, 1e-9);
      ASSERT_LT((core.percept().tip - truthAt(expected).follower_tip.p).norm(), 1e-12);
    }
    (void)core.actuate(truth);
  }
  EXPECT_EQ(looks, 14);  // every 0.15 s over 2 s, the first at t = 0
}

}  // namespace
}  // namespace teleloco::sim
