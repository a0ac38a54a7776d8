#pragma once
/// @file problem.h
/// A strict-priority hierarchy of least-squares levels over kVars variables, with hard bounds
/// shared by every level (paper eq. 5). Capacities are compile-time constants; the numbers of
/// levels and rows in use are set per problem, so a Problem is a plain fixed-size value that is
/// filled every tick without allocating.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "control/model/types.h"

namespace teleloco::hqp {

inline constexpr int kVars = kDof;     ///< variables of the arm's stack (joint velocities)
inline constexpr int kMaxLevels = 4;   ///< priority levels a caller may use
/// Level slots of a problem: one more than kMaxLevels, for the general-row layer's own level.
inline constexpr int kLevelSlots = kMaxLevels + 1;
inline constexpr int kMaxRows = 16;    ///< least-squares rows per level (all its tasks together)
/// The range of a problem's numbers: every bound and damping at most this in magnitude, and
/// the norm of each level's A and of its b too. The solver forms products of three such
/// numbers (Aᵀ A x, μ² x) and squared column norms; under 1e100 those stay far inside double's
/// range (1.8e308), while a damping of 1e200 would square to ∞ and turn the answer into NaN.
/// Problems beyond it are refused, not solved.
inline constexpr double kMaxMagnitude = 1e100;

/// The solver's test of a level's A or b (and the `teleloco hqp` reader's): every entry finite
/// and the norm at most kMaxMagnitude. One vectorised pass (Eigen's allFinite tests entry by
/// entry): a NaN or ∞ makes the squared norm NaN or ∞, which fails the comparison.
template <typename Derived>
bool normInRange(const Eigen::MatrixBase<Derived>& m) {
  return m.squaredNorm() <= kMaxMagnitude * kMaxMagnitude;
}

template <int N>
using BasicVector = Eigen::Matrix<double, N, 1>;
template <int N>
using LevelMatrix = Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor, kMaxRows, N>;
using LevelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;

/// One priority level: the rows of all its tasks, each task's rows scaled by sqrt(weight), so
/// that ‖A x − b‖² = Σ_i w_i ‖A_i x − b_i‖² (soft priority inside a level).
template <int N>
struct BasicLevel {
  LevelMatrix<N> A = LevelMatrix<N>(0, N);
  LevelVector b = LevelVector(0);
  /// Optional damping μ ≥ 0: the level minimises ‖A x − b‖² + μ² ‖x‖², which keeps the answer
  /// bounded and smooth where A loses rank (damped least squares). Lower levels keep A x, not
  /// the damped term, at its optimum.
  double damping = 0.0;
};

/// N variables: kVars for the arm's stack; the general-row layer adds slack variables.
template <int N>
struct BasicProblem {
  static constexpr int kSize = N;
  BasicVector<N> lower = BasicVector<N>::Constant(-1.0);  ///< hard bounds on x, lower ≤ upper
  BasicVector<N> upper = BasicVector<N>::Constant(1.0);
  std::array<BasicLevel<N>, kLevelSlots> levels;
  int level_count = 0;
  /// Damping acts on the first `damped` variables only (the general-row layer's slacks are not
  /// the caller's variables).
  int damped = N;

  /// Empties the levels (bounds stay as they are).
  void clearLevels() {
    for (BasicLevel<N>& l : levels) {
      l.A.resize(0, N);
      l.b.resize(0);
      l.damping = 0.0;
    }
    level_count = 0;
  }

  /// Appends a task ‖A x − b‖² with weight w > 0 to level `level` (0-based, opened if it is the
  /// next one). False, with nothing changed, when a capacity would be exceeded.
  template <typename MatA, typename VecB>
  [[nodiscard]] bool addTask(int level, const Eigen::MatrixBase<MatA>& A,
                             const Eigen::MatrixBase<VecB>& b, double weight = 1.0) {
    if (level < 0 || level >= kLevelSlots || level > level_count) return false;
    BasicLevel<N>& l = levels[static_cast<std::size_t>(level)];
    const Eigen::Index rows = A.rows();
    const Eigen::Index start = l.A.rows();
    if (start + rows > kMaxRows || A.cols() != N || b.size() != rows) return false;
    const double s = std::sqrt(weight);
    l.A.conservativeResize(start + rows, N);
    l.b.conservativeResize(start + rows);
    l.A.middleRows(start, rows) = s * A;
    l.b.segment(start, rows) = s * b;
    if (level == level_count) level_count = level + 1;
    return true;
  }
};

using Vector = BasicVector<kVars>;
using Level = BasicLevel<kVars>;
using Problem = BasicProblem<kVars>;

}  // namespace teleloco::hqp
