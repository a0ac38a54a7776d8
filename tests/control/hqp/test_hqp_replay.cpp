// Every recorded closed-loop tick of bench_hqp's four scenarios (tests/support/hqp_scenarios.h),
// solved by the controller's stack — in order and warm-started, as the controller runs it — and
// by the enumeration reference: every level's objective must agree to 1e-8 relative.
//
// The one explained exception: the solver treats a direction whose singular value is below its
// rank tolerance τ (relative to the level's scale) as absent from that level and leaves it to
// the levels below. Near the Panda's singular, symmetric poses, with a joint held at its bound,
// the CLIK level has such a direction (relative singular value ~1e-10): over the box it changes
// that level's objective by at most 2‖r‖·τ‖A‖‖u − l‖ + (τ‖A‖‖u − l‖)² (r the level's
// residual, u − l the box), about 1e-12 of it, and the reference, exact to rounding, spends it
// there, while the solver gives it to level 2. Such a tick passes only if the first level that
// differs by more than 1e-8 is one the solver does better, and every level above it is worse by
// no more than that bound. Each is listed in the output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "control/hqp/stack.h"
#include "tests/control/hqp/hqp_reference.h"
#include "tests/support/hqp_scenarios.h"
#include "tests/support/panda.h"

namespace teleloco {
namespace {

constexpr double kAgree = 1e-8;  // relative, per level

/// The largest relative gap between the solver's level objectives and the reference's.
double worstGap(const hqp::Result& r, const test::ReferenceSolution& ref) {
  double worst = 0.0;
  for (std::size_t k = 0; k < ref.objectives.size(); ++k) {
    const double f_ref = ref.objectives[k];
    worst = std::max(worst, std::abs(r.objectives[k] - f_ref) / std::max(1.0, f_ref));
  }
  return worst;
}

class HqpReplay : public ::testing::TestWithParam<int> {};

TEST_P(HqpReplay, EveryLevelMatchesTheEnumerationReference) {
  const int which = GetParam();
  const std::vector<test::HqpTick>& ticks = test::hqpScenario(which);
  const StackSettings settings = StackSettings::paperDefaults();
  TaskStack stack(test::pandaModel(), settings);
  int rank_ticks = 0;
  double worst_agreeing = 0.0;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    const test::HqpTick& t = ticks[i];
    const hqp::Result& r = stack.update(*t.data, t.reference, t.qd_previous);
    ASSERT_EQ(r.status, hqp::Status::kOk) << "tick " << i;
    const hqp::Problem& p = stack.problem();
    const test::ReferenceSolution ref = test::solveByEnumeration(p, hqp::kVars);
    ASSERT_TRUE(ref.feasible) << "tick " << i;
    const double gap = worstGap(r, ref);
    if (gap <= kAgree) {
      worst_agreeing = std::max(worst_agreeing, gap);
      continue;
    }
    std::size_t first = 0;  // the first level that differs by more than kAgree
    while (first + 1 < ref.objectives.size() && std::abs(r.objectives[first] - ref.objectives[first]) <=
           kAgree * std::max(1.0, ref.objectives[first])) {
      ++first;
    }
    EXPECT_LT(r.objectives[first], ref.objectives[first])
        << "tick " << i << ": the solver is worse on level " << first + 1 << " by " << gap;
    double spent = 0.0;  // the largest relative loss on a level above `first`
    for (std::size_t k = 0; k < first; ++k) {
      const hqp::Level& level = p.levels[k];
      const double reach =
          settings.solver.rank_tolerance * level.A.norm() * (p.upper - p.lower).norm();
      const double residual = std::sqrt(r.objectives[k]);
      const double allowed = 2.0 * residual * reach + reach * reach;
      EXPECT_LE(r.objectives[k] - ref.objectives[k], allowed)
          << "tick " << i << ": level " << k + 1 << " is worse than the rank tolerance explains";
      spent = std::max(spent, (r.objectives[k] - ref.objectives[k]) / std::max(1.0, ref.objectives[k]));
    }
    ++rank_ticks;
    std::printf("%s, tick %zu: level %zu better by %.3g (relative) with %.3g (relative) of a "
                "level above left to it by the rank tolerance\n",
                test::hqpScenarioName(which), i, first + 1,
                (ref.objectives[first] - r.objectives[first]) / std::max(1.0, ref.objectives[first]),
                spent);
  }
  std::printf("%s: %zu ticks, %zu agree to %.2g (worst %.3g), %d decided by the rank tolerance\n",
              test::hqpScenarioName(which), ticks.size(), ticks.size() - rank_ticks, kAgree,
              worst_agreeing, rank_ticks);
}

INSTANTIATE_TEST_SUITE_P(Scenarios, HqpReplay, ::testing::Range(0, test::kHqpScenarios),
                         [](const ::testing::TestParamInfo<int>& scenario) {
                           std::string name = test::hqpScenarioName(scenario.param);
                           for (char& c : name) c = c == ' ' ? '_' : c;
                           return name;
                         });

}  // namespace
}  // namespace teleloco
