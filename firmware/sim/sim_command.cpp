#include "firmware/sim/sim_command.h"

#include <CLI/CLI.hpp>
#include <iostream>
#include <fstream>
#include <map>
#include <memory>

#include "firmware/data_paths.h"
#include "firmware/option_names.h"
#include "firmware/sim/sim_report.h"
#include "firmware/sim/sim_run.h"

namespace teleloco::cli {
namespace {

struct SimArguments {
  simrun::SimOptions options;
  bool plots = true;
};

int runSim(const SimArguments& arguments) {
  try {
    simrun::SimRun run(arguments.options);
    run.start();
    const simrun::SimSummary summary = run.runToEnd();
    {
      std::ofstream json(arguments.options.out + "/metrics.json");
      json << simrun::metricsJson(run, summary) << '\n';
      if (!json) {
        std::cerr << "teleloco sim: " << arguments.options.out << "/metrics.json: cannot write\n";
        return kExitBadInput;
      }
    }
    simrun::printSummary(std::cout, run, summary);
    if (arguments.plots) {
      if (const std::string problem = simrun::drawPlots(run); !problem.empty()) {
        std::cerr << "teleloco sim: plots not drawn: " << problem << '\n';
      }
    }
    return kExitOk;
  } catch (const simrun::StartupError& e) {
    std::cerr << "teleloco sim: " << e.what() << '\n';
    return e.exitCode();
  }
}

}  // namespace

Subcommand addSimCommand(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand(
      "sim", "Run one of the paper's experiments in the lockstep ODE simulation");
  auto arguments = std::make_shared<SimArguments>();
  simrun::SimOptions& o = arguments->options;
  o.urdf = shippedFile("models/panda/panda.urdf");
  o.stack_config = shippedFile("config/follower_stack.yaml");
  app->add_option("--experiment", o.experiment, "path-tracking | target-selection")
      ->transform(oneOf(experimentNames()));
  app->add_option("--interface", o.interface, "arm | mouse")
      ->transform(oneOf(interfaceNames()));
  app->add_option("--manipulability", o.manipulability, "on | off: the eq. 15 task")
      ->transform(oneOf(onOffNames()));
  app->add_option("--seed", o.seed, "the synthetic operator's seed");
  app->add_option("--out", o.out, "output folder (created)")->capture_default_str();
  app->add_option("--urdf", o.urdf, "arm model")->check(CLI::ExistingFile)->capture_default_str();
  app->add_option("--stack", o.stack_config, "the follower's HQP stack (YAML)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  app->add_option("--time-limit", o.time_limit, "stop after this simulated time [s] (0: the experiment's own)")
      ->check(CLI::Range(0.0, 3600.0));
  app->add_option("--link-latency", o.link_latency, "station↔robot link latency each way [ticks]")
      ->check(CLI::Range(0, 63));
  app->add_option("--path-turns", o.length.path_turns, "a shorter path tracking: turns to draw, (0, 5]")
      ->check(CLI::Range(0.01, 5.0));
  app->add_option("--target-seconds", o.length.target_seconds, "a shorter target selection window [s], (0, 60]")
      ->check(CLI::Range(0.1, 60.0));
  app->add_option("--approach-scale", o.length.approach_scale,
                  "the base starts this fraction of its way from the table, (0, 1]")
      ->check(CLI::Range(0.01, 1.0));
  const std::map<std::string, ControlMode> modes = {{"locomotion", ControlMode::kLocomotion},
                                                    {"manipulation", ControlMode::kManipulation}};
  app->add_option("--initial-mode", o.initial_mode, "locomotion | manipulation: the station's mode at start-up")
      ->transform(oneOf(modes));
  app->add_flag("--realtime", o.realtime, "pace the run to the wall clock (1 simulated s per s)");
  app->add_flag("!--no-plots", arguments->plots, "skip the gnuplot figures");
  return {app, [arguments] { return runSim(*arguments); }};
}

}  // namespace teleloco::cli
