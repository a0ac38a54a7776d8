#pragma once
/// @file program_run.h
/// The frame the deployed programs (robot, station, world) run in, so that they start and fail
/// alike: first the configuration and the model, then the output folder and the stop signals,
/// last the devices and the loop. Every failure is one line "teleloco <program>: why" on stderr
/// and an exit code of firmware/subcommand.h. Start-up only: nothing here runs per tick.

#include <functional>
#include <string>
#include <type_traits>

#include "control/model/model.h"
#include "control/model/urdf_loader.h"
#include "hal/linux/realtime_setup.h"

namespace teleloco::programs {

/// Runs `load`, which reads the configuration and the model (a ConfigError: kExitBadInput; a
/// ModelError: kExitModelError); creates the folder `out` (kExitBadInput if it cannot be) and
/// installs the stop signals; then runs `run`, which opens the devices, runs the loop and returns
/// the exit code (any std::exception out of it: kExitDeviceError). `program` is the subcommand's
/// name, as the messages give it.
int runProgram(const char* program, const std::string& out, const std::function<void()>& load,
               const std::function<int()>& run);

/// The same for a program's usual start-up: `loadConfig` reads the file arguments.config, then
/// the model its config.urdf names; an arguments.time_scale > 0 overrides the file's, and so does
/// an arguments.realtime that is set (programs that have one); `adjust`
/// (may be null) reads or overrides what the program has besides; `run` gets all three.
/// Arguments: the program's command line, with config, out and time_scale.
template <class Arguments, class Config>
int runProgram(const char* program, const Arguments& arguments, Config (*loadConfig)(const std::string&),
               std::type_identity_t<void (*)(const Arguments&, Config&, const Model&)> adjust,
               std::type_identity_t<int (*)(const Arguments&, const Config&, const Model&)> run) {
  Config config;
  Model model;
  const auto load = [&] {
    config = loadConfig(arguments.config);
    model = loadUrdfModel(config.urdf);
    if (arguments.time_scale > 0.0) config.time.time_scale = arguments.time_scale;
    if constexpr (requires { config.realtime.policy = *arguments.realtime; }) {
      if (arguments.realtime) config.realtime.policy = *arguments.realtime;
    }
    if (adjust) adjust(arguments, config, model);
  };
  return runProgram(program, arguments.out, load, [&] { return run(arguments, config, model); });
}

/// Before any device opens: the real-time check on this machine (hal::checkRealtime; throws
/// with kRequired and something missing, prints each missing item with kBestEffort), then
/// memory locked and pre-faulted (hal::lockMemory). Returns what it did so far.
hal::RealtimeReport prepareRealtime(const char* program, const hal::RealtimeSettings& settings);

/// Just before the loop, on its thread, once the other threads exist: hal::scheduleControlThread,
/// the thread named "tl-<program>", and one line on stderr saying what the set-up got.
void enterRealtimeLoop(const char* program, const hal::RealtimeSettings& settings, hal::RealtimeReport& report);

}  // namespace teleloco::programs
