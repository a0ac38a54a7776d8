#include "sim_hal/operator/human_noise.h"

#include <cmath>
#include <numbers>

namespace teleloco::sim {

HumanNoise::HumanNoise(std::uint64_t seed, double tremor_frequency, double tremor_amplitude)
    : rng_(seed), amplitude_(tremor_amplitude) {
  for (std::size_t i = 0; i < 3; ++i) {
    frequency_[i] = tremor_frequency * (1.0 + 0.05 * gaussian());
    phase_[i] = 2.0 * std::numbers::pi * std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  }
}

Vec3 HumanNoise::tremor(double t) const {
  Vec3 out;
  for (std::size_t i = 0; i < 3; ++i) {
    out(static_cast<Eigen::Index>(i)) =
        amplitude_ * std::sin(2.0 * std::numbers::pi * frequency_[i] * t + phase_[i]);
  }
  return out;
}

}  // namespace teleloco::sim
