#pragma once
/// @file human_noise.h
/// The operator's seeded randomness: Gaussian draws (perception, motion end points, choices)
/// and the physiological tremor, a ~9 Hz oscillation per axis with its own phase and a slightly
/// different frequency. std::normal_distribution is deterministic on one standard library.

#include <array>
#include <cstdint>
#include <random>

#include "control/model/types.h"

namespace teleloco::sim {

class HumanNoise {
 public:
  HumanNoise(std::uint64_t seed, double tremor_frequency, double tremor_amplitude);

  double gaussian() { return normal_(rng_); }
  Vec3 gaussian3() {
    const double x = gaussian();
    const double y = gaussian();
    return Vec3(x, y, gaussian());
  }
  /// The hand's tremor at time t [s], per axis [m].
  Vec3 tremor(double t) const;

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double amplitude_;
  std::array<double, 3> frequency_{};
  std::array<double, 3> phase_{};
};

}  // namespace teleloco::sim
