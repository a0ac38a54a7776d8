#include "sim_hal/operator/min_jerk.h"

#include <algorithm>
#include <cmath>

namespace teleloco::sim {

void MinJerkSegment::set(const Vec3& p0, const Vec3& v0, const Vec3& a0, const Vec3& p1,
                         const Vec3& v1, double duration) {
  const double T = std::max(duration, 1e-3);
  const Vec3 h = p1 - p0;
  const double T2 = T * T;
  const double T3 = T2 * T;
  c_[0] = p0;
  c_[1] = v0;
  c_[2] = 0.5 * a0;
  c_[3] = (20.0 * h - (8.0 * v1 + 12.0 * v0) * T - 3.0 * a0 * T2) / (2.0 * T3);
  c_[4] = (-30.0 * h + (14.0 * v1 + 16.0 * v0) * T + 3.0 * a0 * T2) / (2.0 * T3 * T);
  c_[5] = (12.0 * h - 6.0 * (v1 + v0) * T - a0 * T2) / (2.0 * T3 * T2);
  p1_ = p1;
  v1_ = v1;
  duration_ = T;
}

void MinJerkSegment::evaluate(double t, Vec3& p, Vec3& v, Vec3& a) const {
  t = std::max(t, 0.0);
  if (t >= duration_) {
    p = p1_ + v1_ * (t - duration_);
    v = v1_;
    a.setZero();
    return;
  }
  p = c_[0] + t * (c_[1] + t * (c_[2] + t * (c_[3] + t * (c_[4] + t * c_[5]))));
  v = c_[1] + t * (2.0 * c_[2] + t * (3.0 * c_[3] + t * (4.0 * c_[4] + t * 5.0 * c_[5])));
  a = 2.0 * c_[2] + t * (6.0 * c_[3] + t * (12.0 * c_[4] + t * 20.0 * c_[5]));
}

void HandPlanner::reset(const Vec3& p, double t) {
  p_ = p;
  v_.setZero();
  a_.setZero();
  t0_ = t;
  segment_.set(p, v_, a_, p, v_, limits_.min_duration);
}

void HandPlanner::segmentPeaks(double& speed, double& accel) const {
  constexpr int kSamples = 64;
  speed = 0.0;
  accel = 0.0;
  Vec3 p;
  Vec3 v;
  Vec3 a;
  for (int i = 0; i <= kSamples; ++i) {
    segment_.evaluate(segment_.duration() * i / kSamples, p, v, a);
    speed = std::max(speed, v.cwiseQuotient(limits_.speed).norm());
    accel = std::max(accel, a.cwiseQuotient(limits_.accel).norm());
  }
}

void HandPlanner::replan(double t, const Vec3& goal, const Vec3& goal_velocity,
                         double min_duration) {
  advance(t);
  t0_ = t;
  // A goal moving faster than the hand may move is followed at the hand's pace.
  Vec3 v1 = goal_velocity;
  const double v1_weighted = v1.cwiseQuotient(limits_.speed).norm();
  if (v1_weighted > 0.9) v1 *= 0.9 / v1_weighted;
  // Rest-to-rest duration for this distance at the limits, then the shortest of a geometric
  // series of longer ones that keeps the actual (non-rest) segment within them. Longer is not
  // always slower: an initial acceleration persists over a long segment, hence the search, and
  // if nothing fits the gentlest one found. If even that breaks the limits the segment starts
  // without the old acceleration (a jerk, as where two human sub-movements join). No allocation.
  const Vec3 h = goal - p_;
  const double T0 =
      std::max({limits_.min_duration, min_duration, 1.875 * h.cwiseQuotient(limits_.speed).norm(),
                std::sqrt(5.7735 * h.cwiseQuotient(limits_.accel).norm())});
  constexpr double kMargin = 0.97;  // the sampled peak may miss the true one slightly
  for (int attempt = 0; attempt < 2; ++attempt) {
    const Vec3 a0 = attempt == 0 ? a_ : Vec3::Zero();
    double best_T = T0;
    double best_peak = 1e300;
    double T = T0;
    for (int i = 0; i < 32; ++i, T *= 1.15) {
      segment_.set(p_, v_, a0, goal, v1, T);
      double speed = 0.0;
      double accel = 0.0;
      segmentPeaks(speed, accel);
      const double peak = std::max(speed, accel);
      if (peak <= kMargin) {
        best_T = T;
        best_peak = peak;
        break;
      }
      if (peak < best_peak) {
        best_peak = peak;
        best_T = T;
      }
    }
    segment_.set(p_, v_, a0, goal, v1, best_T);
    if (best_peak <= kMargin) break;
  }
}

void HandPlanner::advance(double t) { segment_.evaluate(t - t0_, p_, v_, a_); }

}  // namespace teleloco::sim
