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

inline constexpr int kVars = kDof;     ///< variables (joint velocities)
inline constexpr int kMaxLevels = 4;   ///< priority levels
inline constexpr int kMaxRows = 16;    ///< least-squares rows per level (all its tasks together)

using Vector = Eigen::Matrix<double, kVars, 1>;
using LevelMatrix = Eigen::Matrix<double, Eigen::Dynamic, kVars, Eigen::RowMajor, kMaxRows, kVars>;
using LevelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;

/// One priority level: the rows of all its tasks, each task's rows scaled by sqrt(weight), so
/// that ‖A x − b‖² = Σ_i w_i ‖A_i x − b_i‖² (soft priority inside a level).
struct Level {
  LevelMatrix A = LevelMatrix(0, kVars);
  LevelVector b = LevelVector(0);
  /// Optional damping μ ≥ 0: the level minimises ‖A x − b‖² + μ² ‖x‖², which keeps the answer
  /// bounded and smooth where A loses rank (damped least squares). Lower levels keep A x, not
  /// the damped term, at its optimum.
  double damping = 0.0;
};

struct Problem {
  Vector lower = Vector::Constant(-1.0);  ///< hard bounds on x, lower ≤ upper
  Vector upper = Vector::Constant(1.0);
  std::array<Level, kMaxLevels> levels;
  int level_count = 0;

  /// Empties the levels (bounds stay as they are).
  void clearLevels() {
    for (Level& l : levels) {
      l.A.resize(0, kVars);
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
    if (level < 0 || level >= kMaxLevels || level > level_count) return false;
    Level& l = levels[static_cast<std::size_t>(level)];
    const Eigen::Index rows = A.rows();
    const Eigen::Index start = l.A.rows();
    if (start + rows > kMaxRows || A.cols() != kVars || b.size() != rows) return false;
    const double s = std::sqrt(weight);
    l.A.conservativeResize(start + rows, kVars);
    l.b.conservativeResize(start + rows);
    l.A.middleRows(start, rows) = s * A;
    l.b.segment(start, rows) = s * b;
    if (level == level_count) level_count = level + 1;
    return true;
  }
};

}  // namespace teleloco::hqp
