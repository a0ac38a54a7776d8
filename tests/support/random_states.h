#pragma once
/// @file random_states.h
/// Seeded random joint states within a model's limits, for tests and benchmarks.

#include <random>

#include "control/model/model.h"

namespace teleloco::test {

class RandomStates {
 public:
  RandomStates(const Model& model, unsigned seed) : model_(model), rng_(seed) {}

  /// Uniform within the position limits.
  VecN q() {
    VecN q;
    for (int i = 0; i < kDof; ++i) q(i) = uniform(model_.q_min(i), model_.q_max(i));
    return q;
  }
  /// Uniform within the velocity limits.
  VecN qd() {
    VecN v;
    for (int i = 0; i < kDof; ++i) v(i) = uniform(-model_.qd_max(i), model_.qd_max(i));
    return v;
  }
  /// Uniform in [-bound, bound] per joint.
  VecN symmetric(double bound) {
    VecN v;
    for (int i = 0; i < kDof; ++i) v(i) = uniform(-bound, bound);
    return v;
  }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

 private:
  const Model& model_;
  std::mt19937_64 rng_;
};

}  // namespace teleloco::test
