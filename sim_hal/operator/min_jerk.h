#pragma once
/// @file min_jerk.h
/// The hand's sub-movements: quintic (minimum-jerk) segments between boundary states, and the
/// intermittent planner that starts a new segment from the current state at every replan,
/// lengthening it until the speed and acceleration limits hold. Units are those of the task
/// space (m or rad; the base plan mixes x, y [m] and yaw [rad], hence per-axis limits).

#include <array>

#include "control/model/types.h"

namespace teleloco::sim {

/// p(t) over [0, T] with p, ṗ, p̈ given at both ends (p̈(T) = 0). Past T it continues at the
/// end velocity, as a hand moving with a moving goal would.
class MinJerkSegment {
 public:
  MinJerkSegment() = default;
  void set(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1, const Vec3& v1,
           double duration);
  /// State at t [s] from the segment's start (clamped below at 0).
  void evaluate(double t, Vec3& p, Vec3& v, Vec3& a) const;
  double duration() const { return duration_; }
  /// Rest-to-rest peak speed: 1.875·D/T.
  static double restToRestPeakSpeed(double distance, double duration) {
    return 1.875 * distance / duration;
  }
  /// Rest-to-rest peak acceleration: 10/√3·D/T² ≈ 5.7735·D/T².
  static double restToRestPeakAccel(double distance, double duration) {
    return 5.773502691896258 * distance / (duration * duration);
  }

 private:
  std::array<Vec3, 6> c_{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(),
                         Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  Vec3 p1_ = Vec3::Zero();
  Vec3 v1_ = Vec3::Zero();
  double duration_ = 1.0;
};

struct PlanLimits {
  Vec3 speed = Vec3::Constant(0.35);  ///< per axis: the weighted norm ‖v ⊘ speed‖ stays ≤ 1
  Vec3 accel = Vec3::Constant(1.5);   ///< likewise for the acceleration
  double min_duration = 0.3;          ///< shortest segment [s]
};

class HandPlanner {
 public:
  explicit HandPlanner(const PlanLimits& limits) : limits_(limits) {}

  /// At rest at p, at time t [s].
  void reset(const Vec3& p, double t);
  /// A new segment from the plan's state at t to goal, arriving with goal_velocity (scaled into
  /// the limits) after at least min_duration [s]; lengthened until the limits hold.
  void replan(double t, const Vec3& goal, const Vec3& goal_velocity, double min_duration = 0.0);
  /// Moves the plan to time t [s].
  void advance(double t);

  const Vec3& position() const { return p_; }
  const Vec3& velocity() const { return v_; }
  const Vec3& acceleration() const { return a_; }
  const MinJerkSegment& segment() const { return segment_; }
  const PlanLimits& limits() const { return limits_; }
  /// Largest weighted speed and acceleration of the current segment (sampled) [-].
  void segmentPeaks(double& speed, double& accel) const;

 private:
  PlanLimits limits_;
  MinJerkSegment segment_;
  double t0_ = 0.0;
  Vec3 p_ = Vec3::Zero();
  Vec3 v_ = Vec3::Zero();
  Vec3 a_ = Vec3::Zero();
};

}  // namespace teleloco::sim
