#pragma once
/// @file sim_experiment.h
/// What moves simulated time in `teleloco sim`: each physics step of the world, and once per
/// millisecond the synthetic operator's action on its devices and the referee's observation of
/// the ground truth. It is the lockstep clock's Stepper and the executive's TruthSource.

#include <optional>

#include "control/model/data.h"
#include "firmware/sim/truth_trace.h"
#include "firmware/teleop/robot_system.h"
#include "sim_hal/devices/sim_clock.h"
#include "sim_hal/devices/sim_inputs.h"
#include "sim_hal/operator/path_tracking_referee.h"
#include "sim_hal/operator/operator.h"
#include "sim_hal/operator/target_selection_referee.h"
#include "sim_hal/world/world.h"

namespace teleloco::simrun {

enum class Experiment : unsigned char { kPathTracking, kTargetSelection };

/// A trial's length: the paper's by default; shorter variants keep a hardware-in-the-loop CI run
/// within minutes (issue #10 §4).
struct TrialLength {
  double path_turns = 5.0;       ///< turns of the circle to draw, (0, 5]
  double target_seconds = 60.0;  ///< the target selection window [s], (0, 60]
  double approach_scale = 1.0;   ///< (0, 1]: the base starts this fraction of its way from the table
};

/// Empty if usable, else what is wrong.
const char* validate(const TrialLength& length);

class SimExperiment final : public sim::Stepper, public exec::TruthSource {
 public:
  /// mouse / keys: the interface's input devices (one of them may be null); the referee is
  /// built from the layout; time_limit [s] ends the run even if the referee is not done.
  /// conveyor: the scene's belt (the operator watches it too); everything must outlive this.
  SimExperiment(const Model& model, sim::World& world, Experiment experiment,
                const sim::SceneLayout& layout, sim::Conveyor& conveyor, sim::Operator& op,
                sim::SimMouse* mouse, sim::SimKeyboard* keys, double time_limit,
                const TrialLength& length = {});

  hal::Nanoseconds stepSize() const override { return step_; }
  void step() override;

  void fill(exec::TelemetryRecord& record) const override;
  bool finished() const override;

  Experiment experiment() const { return experiment_; }
  const sim::PathTrackingReferee* pathTracking() const { return path_ ? &*path_ : nullptr; }
  const sim::TargetSelectionReferee* targetSelection() const { return target_ ? &*target_ : nullptr; }
  const sim::Conveyor& conveyor() const { return conveyor_; }
  double time() const { return hal::toSeconds(now_); }
  bool operatorFinished() const { return operator_.finished(); }
  /// The truth at 100 Hz over the run (teleloco world's world.csv and plots).
  const TruthTrace& truthTrace() const { return trace_; }

 private:
  void act();
  void observe();

  const Model& model_;
  sim::World& world_;
  Experiment experiment_;
  sim::Operator& operator_;
  sim::SimMouse* mouse_;
  sim::SimKeyboard* keys_;
  hal::Nanoseconds step_;
  int steps_per_tick_;
  int substep_ = 0;
  hal::Nanoseconds now_ = 0;
  hal::Nanoseconds time_limit_;
  sim::Conveyor& conveyor_;
  std::optional<sim::PathTrackingReferee> path_;
  std::optional<sim::TargetSelectionReferee> target_;
  Data truth_data_{};  // the referee's own model evaluation at the true q
  TruthTrace trace_;
  int ticks_ = 0;
};

}  // namespace teleloco::simrun
