// The `teleloco hqp` JSON line reader and its problem validation (firmware/hqp_json), then the
// solver the command runs on what it accepts (control/hqp: ConstrainedSolver, cold start). The
// input is one line's text. Checks: the reader accepts the problem or names what is wrong (a
// non-empty message, never an exception); an accepted problem is within the solver's capacities
// (1 to kVars variables, at most kMaxLevels levels of at most kMaxRows rows, kMaxGeneralRows
// general rows) with ordered finite bounds on x and C x; the solver's x is finite and within the
// bounds whatever its status, neither the bounds nor the problem are reported invalid (the
// reader refuses what the solver would, e.g. numbers beyond kMaxMagnitude), and solving
// allocates nothing (as in the control loop).
#include "tests/fuzz/fuzz_support.h"

#include <cmath>
#include <memory>

#include "control/hqp/general_rows.h"
#include "firmware/offline/hqp_json.h"

namespace {

using namespace teleloco;

void checkProblem(const cli::HqpInput& input) {
  const hqp::ConstrainedProblem& cp = input.problem;
  const hqp::Problem& p = cp.problem;
  FUZZ_CHECK(input.variables >= 1 && input.variables <= hqp::kVars, "1 to kVars variables");
  FUZZ_CHECK(p.level_count >= 0 && p.level_count <= hqp::kMaxLevels, "at most kMaxLevels levels");
  for (int i = 0; i < hqp::kVars; ++i) {
    FUZZ_CHECK(std::isfinite(p.lower(i)) && std::isfinite(p.upper(i)) && p.lower(i) <= p.upper(i),
               "ordered finite bounds on x");
    if (i >= input.variables) FUZZ_CHECK(p.lower(i) == 0.0 && p.upper(i) == 0.0, "unused variables pinned at 0");
  }
  for (int k = 0; k < p.level_count; ++k) {
    FUZZ_CHECK(p.levels[std::size_t(k)].A.rows() <= hqp::kMaxRows, "at most kMaxRows rows a level");
  }
  FUZZ_CHECK(cp.C.rows() <= hqp::kMaxGeneralRows && cp.lo.size() == cp.C.rows() && cp.hi.size() == cp.C.rows(),
             "at most kMaxGeneralRows general rows, each with its bounds");
  for (Eigen::Index i = 0; i < cp.C.rows(); ++i) FUZZ_CHECK(!(cp.hi(i) < cp.lo(i)), "ordered bounds on C x");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto input = std::make_unique<cli::HqpInput>();  // large: on the heap, once
  static const auto solver = std::make_unique<hqp::ConstrainedSolver>();
  const std::optional<std::string> error = cli::parseHqpProblem(fuzz::text(data, size), *input);
  if (error) {
    FUZZ_CHECK(!error->empty(), "a refused line's message names the problem");
    return 0;
  }
  checkProblem(*input);
  solver->reset();
  const hqp::Result* result = nullptr;
  {
    fuzz::NoAllocation guard("ConstrainedSolver::solve");
    result = &solver->solve(input->problem);
  }
  const hqp::Result& r = *result;
  FUZZ_CHECK(r.status != hqp::Status::kInvalidBounds, "the reader's bounds are never invalid to the solver");
  FUZZ_CHECK(r.status != hqp::Status::kInvalidProblem, "nor is a problem the reader accepts");
  const hqp::Problem& p = input->problem.problem;
  for (int i = 0; i < hqp::kVars; ++i) {
    FUZZ_CHECK(std::isfinite(r.x(i)), "the solver's x is finite");
    const double slack = 1e-9 * std::max(1.0, std::max(std::abs(p.lower(i)), std::abs(p.upper(i))));
    FUZZ_CHECK(r.x(i) >= p.lower(i) - slack && r.x(i) <= p.upper(i) + slack, "and within the bounds");
  }
  return 0;
}
