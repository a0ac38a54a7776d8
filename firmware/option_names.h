#pragma once
/// @file option_names.h
/// The words the command line takes for the options `teleloco sim` and the deployed programs
/// share: one spelling of each, whichever subcommand parses it, read through oneOf().

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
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

/// The option's transformer: one of the map's words, in any case, becomes its value; any other
/// is refused with every word it could have been (CLI11's CheckedTransformer cuts that list off
/// after the first: "Check foo value in {path-tracking->"). The words are lower case.
template <class T>
CLI::Validator oneOf(const std::map<std::string, T>& names) {
  std::string words;
  for (const auto& entry : names) words += (words.empty() ? "" : " | ") + entry.first;
  return CLI::Validator(
      [names, words](std::string& input) -> std::string {
        std::string lower = input;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
        const auto found = names.find(lower);
        if (found == names.end()) return "'" + input + "' is not one of: " + words;
        input = std::to_string(static_cast<long long>(found->second));  // the value, as CLI11 reads it back
        return {};
      },
      words);
}

}  // namespace teleloco::cli
