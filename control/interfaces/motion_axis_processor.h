#pragma once
/// @file motion_axis_processor.h
/// The 3D mouse's "motion axis processor" (paper Sec. II-A-1), in the paper's order, once per
/// 50 Hz sample: raw counts → signed percent (with a dead-band) → masked by the motion mode
/// (manipulation) or re-ordered to [p_x, p_y, ε_z, 0, 0, 0] (locomotion) → moving average over
/// N samples → only the dominant axis kept, with its sign.

#include <array>

#include "control/interfaces/modes.h"
#include "control/model/types.h"

namespace teleloco {

inline constexpr int kMaxAverageWindow = 64;

struct MotionAxisSettings {
  double full_scale = 350.0;            ///< counts at full deflection (some units reach ±500)
  Vec6 dead_band = Vec6::Constant(5.0);  ///< per axis [% of full scale]; rest offsets vanish
  int window = 10;                      ///< N of the moving average [samples], 1…kMaxAverageWindow
};

/// Empty if usable, else what is wrong.
const char* validate(const MotionAxisSettings& settings);

class MotionAxisProcessor {
 public:
  explicit MotionAxisProcessor(const MotionAxisSettings& settings) : settings_(settings) {}

  /// One sample: raw (x, y, z, rx, ry, rz) counts and the current modes. Returns δx_d in signed
  /// percent with at most one non-zero element. A change of control mode empties the window, so
  /// samples mapped for the other mode never leak into this one.
  const Vec6& update(const Vec6& raw_counts, ControlMode control, MotionMode motion);

  /// Signed percent with the dead-band removed continuously: 0 inside it, ±100 at full scale.
  Vec6 normalise(const Vec6& raw_counts) const;

  void reset();
  const Vec6& average() const { return average_; }

 private:
  MotionAxisSettings settings_;
  std::array<Vec6, kMaxAverageWindow> window_{};
  int head_ = 0;
  int filled_ = 0;
  Vec6 sum_ = Vec6::Zero();
  Vec6 average_ = Vec6::Zero();
  Vec6 output_ = Vec6::Zero();
  ControlMode last_mode_ = ControlMode::kLocomotion;
};

}  // namespace teleloco
