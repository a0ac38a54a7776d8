#pragma once
/// @file option_names.h
/// The words the command line takes for the options `teleloco sim` and the deployed programs
/// share, as maps for CLI11's CheckedTransformer: one spelling of each, whichever subcommand
/// parses it.

#include <map>
#include <string>

#include "firmware/sim/sim_experiment.h"
#include "firmware/teleop/teleop_settings.h"
#include "hal/linux/realtime_setup.h"

namespace teleloco::cli {

/// --experiment
inline std::map<std::string, simrun::Experiment> experimentNames() {
  return {{"path-tracking", simrun::Experiment::kPathTracking},
          {"target-selection", simrun::Experiment::kTargetSelection}};
}

/// --interface
inline std::map<std::string, exec::OperatorInterface> interfaceNames() {
  return {{"arm", exec::OperatorInterface::kArm}, {"mouse", exec::OperatorInterface::kMouse}};
}

/// --realtime (robot, station): overrides the file's realtime.policy.
inline std::map<std::string, hal::RealtimePolicy> realtimePolicyNames() {
  return {{"required", hal::RealtimePolicy::kRequired}, {"best-effort", hal::RealtimePolicy::kBestEffort}};
}

/// An on | off switch, e.g. --manipulability.
inline std::map<std::string, bool> onOffNames() { return {{"on", true}, {"off", false}}; }

}  // namespace teleloco::cli
