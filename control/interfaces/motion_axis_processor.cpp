#include "control/interfaces/motion_axis_processor.h"

#include <algorithm>
#include <cmath>

namespace teleloco {

const char* validate(const MotionAxisSettings& s) {
  if (!(s.full_scale > 0.0 && std::isfinite(s.full_scale))) return "full_scale must be positive";
  if (!((s.dead_band.array() >= 0.0).all() && (s.dead_band.array() < 100.0).all())) {
    return "dead_band must be in [0, 100) percent";
  }
  if (s.window < 1 || s.window > kMaxAverageWindow) return "window must be in [1, 64] samples";
  return "";
}

Vec6 MotionAxisProcessor::normalise(const Vec6& raw) const {
  Vec6 out;
  for (int j = 0; j < 6; ++j) {
    double percent = 100.0 * raw(j) / settings_.full_scale;
    if (!std::isfinite(percent)) percent = 0.0;
    percent = std::clamp(percent, -100.0, 100.0);
    const double band = settings_.dead_band(j);
    const double magnitude = std::max(std::abs(percent) - band, 0.0) * 100.0 / (100.0 - band);
    out(j) = std::copysign(magnitude, percent);
  }
  return out;
}

void MotionAxisProcessor::reset() {
  head_ = 0;
  filled_ = 0;
  sum_.setZero();
  average_.setZero();
  output_.setZero();
}

const Vec6& MotionAxisProcessor::update(const Vec6& raw, ControlMode control, MotionMode motion) {
  if (control != last_mode_) {
    reset();
    last_mode_ = control;
  }
  const Vec6 percent = normalise(raw);
  Vec6 mapped = Vec6::Zero();
  if (control == ControlMode::kLocomotion) {
    mapped << percent(0), percent(1), percent(5), 0.0, 0.0, 0.0;
  } else if (motion == MotionMode::kTranslation) {
    mapped.head<3>() = percent.head<3>();
  } else {
    mapped.tail<3>() = percent.tail<3>();
  }

  // Moving average over the last N samples (a ring; the sum is renewed every N samples so that
  // rounding cannot drift).
  const int n = settings_.window;
  if (filled_ == n) sum_ -= window_[static_cast<std::size_t>(head_)];
  window_[static_cast<std::size_t>(head_)] = mapped;
  sum_ += mapped;
  head_ = (head_ + 1) % n;
  filled_ = std::min(filled_ + 1, n);
  if (head_ == 0) {
    sum_.setZero();
    for (int i = 0; i < filled_; ++i) sum_ += window_[static_cast<std::size_t>(i)];
  }
  average_ = sum_ / n;  // the paper's 1/N Σ: an empty window's missing samples count as zero

  // Dominant axis.
  output_.setZero();
  Eigen::Index j = 0;
  const double largest = average_.cwiseAbs().maxCoeff(&j);
  if (largest > 0.0) output_(j) = average_(j);
  return output_;
}

}  // namespace teleloco
