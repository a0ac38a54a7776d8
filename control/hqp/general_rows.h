#pragma once
/// @file general_rows.h
/// Hard general constraints lo ≤ C x ≤ hi shared by every level, on top of the bound-only
/// solver: each row gets a slack s_i ∈ [lo_i, hi_i], and a first level holds C x − s = 0.
/// Lower levels keep that level at its optimum, so the rows are hard for all of them; if they
/// cannot all hold within the bounds, x minimises ‖C x − s‖ and the status says so.

#include "control/hqp/problem.h"
#include "control/hqp/solver.h"

namespace teleloco::hqp {

inline constexpr int kMaxGeneralRows = 6;

using GeneralMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, kVars, Eigen::RowMajor, kMaxGeneralRows, kVars>;
using GeneralVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxGeneralRows, 1>;

struct ConstrainedProblem {
  Problem problem;  ///< bounds and at most kMaxLevels levels
  GeneralMatrix C = GeneralMatrix(0, kVars);
  GeneralVector lo = GeneralVector(0);
  GeneralVector hi = GeneralVector(0);
};

class ConstrainedSolver {
 public:
  explicit ConstrainedSolver(Settings settings = {}) : solver_(settings) {}

  /// Solves; objectives are those of the caller's levels. Warm-started like Solver.
  const Result& solve(const ConstrainedProblem& problem);
  void reset();

 private:
  static constexpr int kAugmented = kVars + kMaxGeneralRows;
  BasicSolver<kAugmented> solver_;
  BasicProblem<kAugmented> augmented_;
  Result result_;
};

}  // namespace teleloco::hqp
