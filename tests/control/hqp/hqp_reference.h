#pragma once
/// @file hqp_reference.h
/// An independent, exact solution of the strict-priority hierarchy by enumeration: for each
/// level, every pattern of "free / at lower / at upper" over the variables in use, each solved as
/// an equality-constrained least-squares problem by SVD, the best feasible one kept. Exact
/// because a vertex of a level's optimal face is the unique minimiser of its pattern. Slow
/// (3^n patterns a level) and allocating: test-only.

#include <Eigen/Core>
#include <vector>

#include "control/hqp/general_rows.h"
#include "control/hqp/problem.h"

namespace teleloco::test {

struct ReferenceSolution {
  Eigen::VectorXd x;
  std::vector<double> objectives;  ///< ‖A_k x − b_k‖² per level
  bool feasible = true;
};

/// Solves p over its first `used` variables; the others must have lower == upper. General rows
/// (lo ≤ C x ≤ hi) take part in the enumeration as "inactive / at lo / at hi".
ReferenceSolution solveByEnumeration(const hqp::ConstrainedProblem& p, int used);
ReferenceSolution solveByEnumeration(const hqp::Problem& p, int used);

}  // namespace teleloco::test
