#pragma once
/// @file truth_trace.h
/// The ground truth of an experiment at 100 Hz — the tip and the base in W and the true
/// manipulability — kept by the experiment for `teleloco world`'s plots and world.csv (in
/// `teleloco sim` the robot's telemetry carries the same truth). Preallocated for the whole run:
/// recording allocates nothing; samples past the capacity are counted, not kept.

#include <cstdint>
#include <string>
#include <vector>

#include "control/model/types.h"

namespace teleloco::simrun {

struct TruthSample {
  double time = 0.0;          ///< [s]
  Vec3 tip = Vec3::Zero();    ///< the follower's tip in W [m]
  Vec3 base = Vec3::Zero();   ///< x, y [m], yaw [rad] in W
  double manipulability = 0.0;
};

class TruthTrace {
 public:
  /// Room for `seconds` of samples at 100 Hz.
  explicit TruthTrace(double seconds);
  void record(const TruthSample& sample);
  const std::vector<TruthSample>& samples() const { return samples_; }
  std::uint64_t dropped() const { return dropped_; }
  /// Writes the CSV (time, truth_tip0..2, truth_base0..2, m: the names of the robot's log, so one
  /// plot script reads both). Empty on success, else what went wrong.
  std::string writeCsv(const std::string& path) const;

 private:
  std::size_t limit_;  // reserved at construction: recording never grows the vector
  std::vector<TruthSample> samples_;
  std::uint64_t dropped_ = 0;
};

}  // namespace teleloco::simrun
