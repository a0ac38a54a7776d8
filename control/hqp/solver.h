#pragma once
/// @file solver.h
/// Exact strict-priority (lexicographic) least squares under hard bounds: level k minimises
/// ‖A_k x − b_k‖² over the points that keep every higher level j at its optimum
/// (A_j x = A_j x*_j, paper eq. 5) and satisfy lower ≤ x ≤ upper.
///
/// Each level is a primal active-set method on the bounds, in the nullspace of the higher
/// levels (an orthonormal basis, narrowed level by level): the iterate is always feasible, the
/// objective never rises, rank is decided by pivoted QR with one tolerance on each matrix's
/// own scale (see Settings), and the iterations are capped for the whole solve. When the cap
/// is hit the best feasible point found so far is returned with kIterationLimit. The
/// working set of each level is kept and seeds the next solve (warm start). No allocation, no
/// exceptions.

#include <Eigen/Core>
#include <array>

#include "control/hqp/problem.h"

namespace teleloco::hqp {

enum class Status : unsigned char {
  kOk,              ///< every level solved to optimality
  kIterationLimit,  ///< the cap was hit: x is feasible and the best point found
  kInvalidBounds,   ///< lower > upper, or a bound non-finite or beyond kMaxMagnitude: x is the
                    ///< previous answer, unchanged (there is no box to clip it to)
  kInvalidProblem,  ///< a level's A or b non-finite or its norm beyond kMaxMagnitude, a damping
                    ///< negative or beyond it, or too many levels/rows: x is the previous
                    ///< answer, clipped
  kInfeasibleConstraints,  ///< the general rows cannot all hold within the bounds: x minimises
                           ///< their violation, and the levels are solved from there
};

const char* toString(Status status);

struct Settings {
  int max_iterations = 64;      ///< active-set iterations for the whole solve (all levels)
  /// Pivots below this count as zero: relative to a level's largest coefficient for its own
  /// rows, absolute for the held bounds (rows of an orthonormal basis, scale 1).
  double rank_tolerance = 1e-9;
};

template <int N>
struct BasicResult {
  Status status = Status::kOk;
  BasicVector<N> x = BasicVector<N>::Zero();
  std::array<double, kLevelSlots> objectives{};  ///< ‖A_k x − b_k‖² per level (no damping term)
  int iterations = 0;
};

/// The solver for N variables (instantiated for kVars and for the general-row layer).
template <int N>
class BasicSolver {
 public:
  using Problem = BasicProblem<N>;
  using Level = BasicLevel<N>;
  using Vector = BasicVector<N>;
  using Result = BasicResult<N>;

  explicit BasicSolver(Settings settings = {}) : settings_(settings) {}

  /// Solves the hierarchy. Warm-started from the previous solve's working sets unless reset().
  const Result& solve(const Problem& problem);

  /// Forget the previous solve (cold start).
  void reset();

  const Result& result() const { return result_; }
  const Settings& settings() const { return settings_; }

 private:
  /// Per variable: 0 free, −1 held at its lower bound, +1 held at its upper bound.
  using ActiveSet = std::array<signed char, N>;
  using Basis = Eigen::Matrix<double, N, Eigen::Dynamic, 0, N, N>;

  bool solveLevel(const Problem& p, const Level& level, ActiveSet& active, Vector& x,
                  int& iterations_left);
  void narrowNullspace(const Level& level);
  /// Z_ C: the directions, in the variables, of C given in Z_'s coordinates.
  void toVariables(const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>& coordinates,
                   Basis& directions) const;

  Settings settings_;
  Result result_;
  std::array<ActiveSet, kLevelSlots> warm_{};  // the working sets the last solve ended with
  bool have_warm_ = false;
  // Orthonormal basis of the directions that keep every higher level at its optimum
  // (the nullspace of their stacked A); all of R^N before the first level.
  Basis Z_ = Basis(N, 0);
  // Z_ is the identity until the first level with rows narrows it: the products with it are
  // skipped then (the top level, the largest, works on all of R^N).
  bool z_is_identity_ = false;
  // The current level's nullspace when it is one direction and the level's own solve already
  // had it (oneNullDirection in solver.cpp: the top level with at most one bound held and no
  // damping, the paper's pose task's usual case): narrowNullspace then factorises nothing.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N> level_nullspace_;
  bool level_nullspace_known_ = false;
};

using Result = BasicResult<kVars>;
using Solver = BasicSolver<kVars>;

}  // namespace teleloco::hqp
