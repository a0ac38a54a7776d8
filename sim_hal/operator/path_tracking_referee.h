#pragma once
/// @file path_tracking_referee.h
/// Experiment 2's referee (Table II): watches the world's ground truth, never the operator.

#include "control/metrics/metrics.h"
#include "sim_hal/world/scene.h"
#include "sim_hal/world/truth.h"

namespace teleloco::sim {

struct PathTrackingRefereeSettings {
  double start_distance = 0.02;   ///< |r̃| below which drawing starts [m]
  double plane_tolerance = 0.03;  ///< |z − centre z| allowed for the start [m]
  double turns = 5.0;             ///< turns to draw
  double timeout = 300.0;         ///< the trial is abandoned after this time [s]
};

/// Drawing starts when the tip first comes within start_distance of the path while in the
/// circle's plane; from then on every tick is scored (PathTrackingMetrics) and the tip's angle
/// about the centre is unwrapped; the trial is done after `turns` net turns (either direction).
class PathTrackingReferee {
 public:
  explicit PathTrackingReferee(const Circle& circle,
                               const PathTrackingRefereeSettings& settings = {});

  /// One tick: the truth after the step, the follower's manipulability m(q) and the tick [s].
  void observe(const WorldTruth& truth, double manipulability, double dt);

  bool drawing() const { return drawing_; }
  bool done() const { return done_; }
  /// Past the timeout without being done.
  bool passedTimeout() const { return passed_timeout_; }
  /// Net turns drawn so far (unwrapped angle / 2π, absolute).
  double turns() const;
  /// From t = 0 to done [s] (the time so far while not done).
  double taskTime() const { return t_task_; }
  /// From the start of drawing to done [s].
  double drawTime() const { return t_draw_; }
  const PathTrackingMetrics& metrics() const { return metrics_; }

 private:
  Circle circle_;
  PathTrackingRefereeSettings settings_;
  PathTrackingMetrics metrics_;
  bool drawing_ = false;
  bool done_ = false;
  bool passed_timeout_ = false;
  double t_start_ = 0.0;
  double t_task_ = 0.0;
  double t_draw_ = 0.0;
  double last_angle_ = 0.0;
  double unwrapped_ = 0.0;  // angle travelled since drawing started [rad]
};

}  // namespace teleloco::sim
