#include "firmware/sim/sim_experiment.h"

#include <cmath>

#include "control/model/indices.h"
#include "control/model/kinematics.h"

namespace teleloco::simrun {

const char* validate(const TrialLength& length) {
  if (!(length.path_turns > 0.0 && length.path_turns <= 5.0)) return "path_turns must be in (0, 5]";
  if (!(length.target_seconds > 0.0 && length.target_seconds <= 60.0)) return "target_seconds must be in (0, 60] s";
  if (!(length.approach_scale > 0.0 && length.approach_scale <= 1.0)) return "approach_scale must be in (0, 1]";
  return "";
}

SimExperiment::SimExperiment(const Model& model, sim::World& world, Experiment experiment,
                             const sim::SceneLayout& layout, sim::Conveyor& conveyor,
                             sim::Operator& op, sim::SimMouse* mouse, sim::SimKeyboard* keys,
                             double time_limit, const TrialLength& length)
    : model_(model),
      world_(world),
      experiment_(experiment),
      operator_(op),
      mouse_(mouse),
      keys_(keys),
      step_(static_cast<hal::Nanoseconds>(std::llround(world.step_size() * 1e9))),
      steps_per_tick_(static_cast<int>(hal::kMillisecond / step_)),
      time_limit_(static_cast<hal::Nanoseconds>(std::llround(time_limit * 1e9))),
      conveyor_(conveyor),
      trace_(time_limit) {
  if (experiment == Experiment::kPathTracking) {
    sim::PathTrackingRefereeSettings referee;
    referee.turns = length.path_turns;
    path_.emplace(layout.table.path, referee);
  } else {
    sim::TargetSelectionRefereeSettings referee;
    referee.duration = length.target_seconds;
    target_.emplace(conveyor_, referee);
  }
}

void SimExperiment::step() {
  if (substep_ == 0) act();
  world_.step();
  now_ += step_;
  if (++substep_ == steps_per_tick_) {
    substep_ = 0;
    observe();
  }
}

void SimExperiment::act() {
  const sim::OperatorAction& action = operator_.act(world_.truth());
  if (mouse_) mouse_->set(action.mouse_axes, action.mouse_buttons, now_);
  if (keys_) {  // the arm interface: keys and the hand on the leader's handle
    keys_->set(action.keys_held, now_);
    world_.setHandWrench(action.hand_wrench);
  }
}

void SimExperiment::observe() {
  const sim::WorldTruth& truth = world_.truth();
  const bool sample = ticks_++ % 10 == 0;  // the trace's 100 Hz
  if (path_ || sample) {
    forwardKinematics(model_, truth_data_, truth.follower_q);
    computeJacobian(truth_data_);
    computeManipulability(truth_data_);
  }
  if (path_) {
    path_->observe(truth, truth_data_.m, 1e-3);
  } else {
    target_->observe(truth);
  }
  if (sample) trace_.record({hal::toSeconds(now_), truth.follower_tip.p, truth.base_pose, truth_data_.m});
}

void SimExperiment::fill(exec::TelemetryRecord& record) const {
  const sim::WorldTruth& truth = world_.truth();
  for (int i = 0; i < 3; ++i) {
    record.truth_tip[std::size_t(i)] = truth.follower_tip.p(i);
    record.truth_base[std::size_t(i)] = truth.base_pose(i);
  }
}

bool SimExperiment::finished() const {
  if (now_ >= time_limit_) return true;
  if (path_) return path_->done() || path_->passedTimeout();
  return target_->done();
}

}  // namespace teleloco::simrun
