#pragma once
/// @file metrics.h
/// The experiments' measures (paper Tables I and II). Accumulators take one sample per tick with
/// its duration, so the integrals of Table II are time-weighted exactly as defined.

#include "control/model/types.h"

namespace teleloco {

/// Path tracking against a circle (Table II): r̃ = |r_EE − centre| − radius in the circle's
/// plane; e_RMS = sqrt(1/T ∫ r̃²), μ_e = 1/T ∫ r̃, σ_e = sqrt(1/T ∫ (r̃ − μ_e)²); and
/// μ_m = 1/T ∫ m over the same samples.
class PathTrackingMetrics {
 public:
  /// The circle: centre, radius [m] and the unit normal of its plane.
  PathTrackingMetrics(const Vec3& centre, double radius, const Vec3& normal = Vec3::UnitZ());

  /// One sample of the end-effector position [m] and the manipulability, lasting dt [s].
  void add(const Vec3& position, double manipulability, double dt);

  double duration() const { return time_; }
  double rms() const;
  double mean() const;
  double standardDeviation() const;
  double meanManipulability() const;
  /// Signed radial error of a position [m].
  double radialError(const Vec3& position) const;

 private:
  Vec3 centre_;
  double radius_;
  Vec3 normal_;
  double time_ = 0.0;
  double sum_ = 0.0;      // ∫ r̃
  double sum_sq_ = 0.0;   // ∫ r̃²
  double sum_m_ = 0.0;    // ∫ m
};

/// Target selection scoring (Table I): red 3, yellow 2, green 1 point; a wrong hit −1.
enum class TargetColour : unsigned char { kRed, kYellow, kGreen };

struct TargetScore {
  int red = 0;
  int yellow = 0;
  int green = 0;
  int wrong = 0;
  void hit(TargetColour colour);
  void miss() { ++wrong; }
  int score() const { return 3 * red + 2 * yellow + green - wrong; }
};

}  // namespace teleloco
