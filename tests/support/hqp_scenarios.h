#pragma once
/// @file hqp_scenarios.h
/// Recorded 1 kHz closed-loop trajectories of the Panda under the paper's stack, in four regimes
/// (nominal, bounds active, near a joint limit, near a singularity): the ticks bench_hqp times
/// and test_hqp_replay checks against the enumeration reference. Recorded once per program.

#include <memory>
#include <vector>

#include "control/hqp/stack.h"
#include "control/model/data.h"

namespace teleloco::test {

/// One tick as the controller saw it: the model at the measured state, the tip reference and
/// the previous command (for the acceleration bound).
struct HqpTick {
  std::unique_ptr<Data> data;
  TipReference reference;
  VecN qd_previous;
};

inline constexpr int kHqpScenarios = 4;
inline constexpr int kHqpScenarioTicks = 2000;

/// "nominal", "bounds active", "near joint limit", "near singularity".
const char* hqpScenarioName(int which);

/// The ticks of scenario `which` (0 … kHqpScenarios − 1), in order.
const std::vector<HqpTick>& hqpScenario(int which);

}  // namespace teleloco::test
