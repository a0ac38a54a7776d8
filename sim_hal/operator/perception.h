#pragma once
/// @file perception.h
/// The operator's senses: the ground truth as it was a reaction delay ago (a ring of past
/// truths, filled every tick), and the noisy estimate formed at each look (replan).

#include <cstddef>

#include "sim_hal/operator/human_noise.h"
#include "sim_hal/operator/timed_ring.h"
#include "sim_hal/world/truth.h"

namespace teleloco::sim {

/// What the operator believes at a look, from the delayed truth plus perception noise.
struct Percept {
  double time = 0.0;                 ///< the (past) time the percept shows [s]
  Vec3 tip = Vec3::Zero();           ///< follower tip position [m], W
  Mat3 tip_R = Mat3::Identity();     ///< follower tip orientation (EE frame in W)
  Vec3 base = Vec3::Zero();          ///< base x, y [m], yaw [rad], W
  Vec3 base_twist = Vec3::Zero();    ///< base v_x, v_y [m/s] (W), ω [rad/s]
  Vec3 tip_velocity = Vec3::Zero();  ///< [m/s], W
};

class DelayedPerception {
 public:
  /// ≥ 0.5 s of history at 1 kHz.
  static constexpr std::size_t kCapacity = 512;

  /// delay [s], at most 0.5.
  explicit DelayedPerception(double delay);

  /// Records the truth of this tick.
  void push(const WorldTruth& truth) { ring_.push(truth.time, truth); }
  /// The truth of `delay` ago (the first one until that much time has passed).
  const WorldTruth& perceived(double now) const { return ring_.at(now - delay_); }
  const WorldTruth& newest() const { return ring_.newest(); }
  double delay() const { return delay_; }

  /// A look at time now: the delayed truth with noise on positions and heading.
  Percept look(double now, HumanNoise& noise, double sigma_position, double sigma_yaw) const;

 private:
  double delay_;
  TimedRing<WorldTruth, kCapacity> ring_;
};

}  // namespace teleloco::sim
