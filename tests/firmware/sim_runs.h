#pragma once
// Running `teleloco sim` in-process for the tests: options with the source tree's model and
// stack, a fresh output folder per run, and a cache so that several tests share one run.

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "firmware/sim/sim_report.h"
#include "firmware/sim/sim_run.h"
#include "tests/support/source_dir.h"

namespace teleloco::test {

inline simrun::SimOptions simOptions(simrun::Experiment experiment, exec::OperatorInterface interface,
                                     bool manipulability, std::uint64_t seed, const std::string& tag) {
  simrun::SimOptions o;
  o.experiment = experiment;
  o.interface = interface;
  o.manipulability = manipulability;
  o.seed = seed;
  o.urdf = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
  o.stack_config = std::string(teleloco::test::sourceDir()) + "/config/follower_stack.yaml";
  o.out = (std::filesystem::temp_directory_path() / ("teleloco_sim_test_" + tag)).string();
  std::filesystem::remove_all(o.out);
  return o;
}

/// The metrics.json document of a whole run.
inline nlohmann::json runSim(const simrun::SimOptions& options) {
  simrun::SimRun run(options);
  run.start();
  const simrun::SimSummary summary = run.runToEnd();
  return nlohmann::json::parse(simrun::metricsJson(run, summary));
}

/// Whole runs, each computed once per test program.
inline const nlohmann::json& cachedRun(simrun::Experiment experiment,
                                       exec::OperatorInterface interface, bool manipulability,
                                       std::uint64_t seed) {
  static std::map<std::tuple<int, int, bool, std::uint64_t>, nlohmann::json> cache;
  const auto key = std::make_tuple(int(experiment), int(interface), manipulability, seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    const std::string tag = std::to_string(int(experiment)) + "_" + std::to_string(int(interface)) +
                            "_" + std::to_string(manipulability) + "_" + std::to_string(seed);
    it = cache.emplace(key, runSim(simOptions(experiment, interface, manipulability, seed, tag))).first;
  }
  return it->second;
}

}  // namespace teleloco::test
