#pragma once
/// @file target_selection_referee.h
/// Experiment 1's referee (Table I): moves the belt to the truth's time, detects touches of the
/// follower's tip from the ground truth and scores them.

#include "control/metrics/metrics.h"
#include "sim_hal/world/scene.h"
#include "sim_hal/world/truth.h"

namespace teleloco::sim {

struct TargetSelectionRefereeSettings {
  double start_time = 0.0;     ///< the one-minute window opens [s]
  double duration = 60.0;      ///< [s] (paper)
  double touch_height = 0.01;  ///< a touch: the tip descends below surface + this [m]
  double rearm_height = 0.03;  ///< and must rise above surface + this before the next [m]
};

class TargetSelectionReferee {
 public:
  /// conveyor: updated by observe(); it must outlive the referee.
  explicit TargetSelectionReferee(Conveyor& conveyor,
                                  const TargetSelectionRefereeSettings& settings = {});

  /// One tick: updates the conveyor to truth.time, then scores an edge-triggered touch.
  void observe(const WorldTruth& truth);

  bool done() const { return done_; }
  const TargetScore& score() const { return score_; }
  int touches() const { return touches_; }

 private:
  Conveyor& conveyor_;
  TargetSelectionRefereeSettings settings_;
  TargetScore score_;
  bool armed_ = false;  // the tip has been above the re-arm height since the last touch
  bool done_ = false;
  int touches_ = 0;
};

}  // namespace teleloco::sim
