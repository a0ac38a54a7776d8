#pragma once
/// @file hqp_reference.h
/// An independent, exact solution of the strict-priority hierarchy by enumeration: for each
/// level, every pattern of "free / at lower / at upper" over the variables in use, each solved as
/// an equality-constrained least-squares problem by SVD, the best feasible one kept. Exact
/// because a vertex of a level's optimal face is the unique minimiser of its pattern.
/// Branch and bound skips whole families of patterns without changing the answer: fixing a
/// variable or holding a row only adds equalities, so the minimiser with some choices still
/// open bounds every pattern below it, and a family whose bound is no better than the best
/// feasible pattern found cannot hold a better one. Allocating: test-only.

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
struct ReferenceOptions {
  /// Singular values below this, relative to the largest, count as zero. Where a problem has
  /// singular values near the cutoff its answer depends on it: moving the cutoff shows that.
  double rank_cutoff = 1e-10;
  /// false visits all 3^(used + rows) patterns of each level (to check the pruning).
  bool prune = true;
};

ReferenceSolution solveByEnumeration(const hqp::ConstrainedProblem& p, int used,
                                     const ReferenceOptions& options = {});
ReferenceSolution solveByEnumeration(const hqp::Problem& p, int used,
                                     const ReferenceOptions& options = {});

}  // namespace teleloco::test
