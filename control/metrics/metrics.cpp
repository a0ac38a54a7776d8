#include "control/metrics/metrics.h"

#include <algorithm>
#include <cmath>

namespace teleloco {

PathTrackingMetrics::PathTrackingMetrics(const Vec3& centre, double radius, const Vec3& normal)
    : centre_(centre), radius_(radius), normal_(normal.normalized()) {}

double PathTrackingMetrics::radialError(const Vec3& position) const {
  Vec3 d = position - centre_;
  d -= normal_.dot(d) * normal_;  // in the circle's plane
  return d.norm() - radius_;
}

void PathTrackingMetrics::add(const Vec3& position, double manipulability, double dt) {
  const double e = radialError(position);
  time_ += dt;
  sum_ += e * dt;
  sum_sq_ += e * e * dt;
  sum_m_ += manipulability * dt;
}

double PathTrackingMetrics::rms() const { return time_ > 0 ? std::sqrt(sum_sq_ / time_) : 0.0; }
double PathTrackingMetrics::mean() const { return time_ > 0 ? sum_ / time_ : 0.0; }
double PathTrackingMetrics::standardDeviation() const {
  // 1/T ∫ (r̃ − μ)² = 1/T ∫ r̃² − μ².
  if (time_ <= 0) return 0.0;
  const double mu = mean();
  return std::sqrt(std::max(sum_sq_ / time_ - mu * mu, 0.0));
}
double PathTrackingMetrics::meanManipulability() const { return time_ > 0 ? sum_m_ / time_ : 0.0; }

void TargetScore::hit(TargetColour colour) {
  switch (colour) {
    case TargetColour::kRed: ++red; break;
    case TargetColour::kYellow: ++yellow; break;
    case TargetColour::kGreen: ++green; break;
  }
}

}  // namespace teleloco
