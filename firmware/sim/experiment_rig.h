#pragma once
/// @file experiment_rig.h
/// The hardware side of one of the paper's experiments: the scene, the ODE world, the belt, the
/// synthetic operator on its simulated input devices, and the referee (SimExperiment). The one
/// composition `teleloco sim` (in-process, lockstep) and `teleloco world` (the hardware of a
/// hardware-in-the-loop run, behind the real protocols) both build.

#include <memory>

#include "control/model/model.h"
#include "firmware/sim/sim_experiment.h"
#include "firmware/teleop/teleop_settings.h"
#include "sim_hal/devices/sim_inputs.h"
#include "sim_hal/operator/operator.h"
#include "sim_hal/world/scene.h"
#include "sim_hal/world/world.h"

namespace teleloco::simrun {

struct ExperimentOptions {
  Experiment experiment = Experiment::kPathTracking;
  exec::OperatorInterface interface = exec::OperatorInterface::kArm;
  std::uint64_t seed = 1;
  double time_limit = 0.0;  ///< [s]; 0: the experiment's own (defaultTimeLimit)
  TrialLength length{};
};

/// The time limit used when options.time_limit is 0 [s].
double defaultTimeLimit(Experiment experiment);

/// The controllers' settings the scene implies: the leader's pivot and posture, the base's start
/// (the rest at its defaults). manipulability: eq. 15 on or off.
exec::TeleopSettings sceneSettings(const Model& model, const sim::SceneLayout& layout,
                                   exec::OperatorInterface interface, bool manipulability);

class ExperimentRig {
 public:
  /// settings: what the controllers run with (the operator knows its devices' mappings, the
  /// world the base's geometry). Throws std::invalid_argument naming what is wrong.
  ExperimentRig(const Model& model, const ExperimentOptions& options, const exec::TeleopSettings& settings);

  static sim::SceneLayout layoutFor(const ExperimentOptions& options);

  const sim::SceneLayout& layout() const { return layout_; }
  sim::World& world() { return *world_; }
  SimExperiment& experiment() { return *experiment_; }
  const SimExperiment& experiment() const { return *experiment_; }
  /// The operator's devices: the mouse with the mouse interface, the keys with the arm's.
  sim::SimMouse* mouse() { return mouse_.get(); }
  sim::SimKeyboard* keys() { return keys_.get(); }
  double timeLimit() const { return time_limit_; }

 private:
  sim::SceneLayout layout_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimMouse> mouse_;
  std::unique_ptr<sim::SimKeyboard> keys_;
  std::unique_ptr<sim::Conveyor> conveyor_;
  std::unique_ptr<sim::Operator> operator_;
  std::unique_ptr<SimExperiment> experiment_;
  double time_limit_ = 0.0;
};

}  // namespace teleloco::simrun
