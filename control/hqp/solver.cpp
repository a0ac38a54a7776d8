#include "control/hqp/solver.h"

#include "control/hqp/general_rows.h"
#include "control/hqp/least_squares.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace teleloco::hqp {
namespace {

template <int N>
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>;
template <int N>
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, N, 1>;
// A level's rows plus its damping rows.
template <int N>
using Stack = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows + N, N>;
template <int N>
using StackVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows + N, 1>;
template <int N>
using Span = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N + kMaxRows>;

template <int N>
bool finite(const BasicProblem<N>& p) {
  if (!p.lower.allFinite() || !p.upper.allFinite()) return false;
  for (int k = 0; k < p.level_count; ++k) {
    const BasicLevel<N>& l = p.levels[static_cast<std::size_t>(k)];
    if (!l.A.allFinite() || !l.b.allFinite() || !std::isfinite(l.damping) || l.damping < 0.0) {
      return false;
    }
  }
  return true;
}

template <int N>
BasicVector<N> clip(const BasicVector<N>& x, const BasicProblem<N>& p) {
  return x.cwiseMax(p.lower).cwiseMin(p.upper);
}

}  // namespace

const char* toString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kIterationLimit: return "iteration_limit";
    case Status::kInvalidBounds: return "invalid_bounds";
    case Status::kInvalidProblem: return "invalid_problem";
    case Status::kInfeasibleConstraints: return "infeasible_constraints";
  }
  return "unknown";
}

template <int N>
void BasicSolver<N>::reset() {
  have_warm_ = false;
  result_ = Result{};
}

template <int N>
const typename BasicSolver<N>::Result& BasicSolver<N>::solve(const Problem& p) {
  result_.iterations = 0;
  result_.objectives.fill(0.0);
  if (!p.lower.allFinite() || !p.upper.allFinite() || (p.lower.array() > p.upper.array()).any()) {
    result_.status = Status::kInvalidBounds;
    return result_;
  }
  if (!finite(p) || p.level_count < 0 || p.level_count > kLevelSlots) {
    result_.status = Status::kInvalidProblem;
    result_.x = clip(result_.x, p);
    return result_;
  }

  // Start from the previous answer (or zero), inside the bounds.
  Vector x = clip(have_warm_ ? result_.x : Vector::Zero(), p);
  E_.resize(0, N);
  ActiveSet active{};
  int iterations_left = settings_.max_iterations;
  Status status = Status::kOk;
  for (int k = 0; k < p.level_count; ++k) {
    const auto level_index = static_cast<std::size_t>(k);
    const Level& level = p.levels[level_index];
    // Working set: what the higher level ended with, what this level ended with last tick
    // where it still holds, and every variable whose bounds pin it.
    for (int i = 0; i < N; ++i) {
      const auto v = static_cast<std::size_t>(i);
      const signed char warm = have_warm_ ? warm_[level_index][v] : 0;
      if (p.lower(i) == p.upper(i)) {
        active[v] = -1;
      } else if (active[v] == 0 && warm < 0 && x(i) == p.lower(i)) {
        active[v] = -1;
      } else if (active[v] == 0 && warm > 0 && x(i) == p.upper(i)) {
        active[v] = 1;
      }
    }
    if (E_.rows() < N && status == Status::kOk) {
      if (!solveLevel(p, level, active, x, iterations_left)) status = Status::kIterationLimit;
    }
    warm_[level_index] = active;
    appendEqualities(level);
  }
  for (int k = 0; k < p.level_count; ++k) {
    const Level& level = p.levels[static_cast<std::size_t>(k)];
    result_.objectives[static_cast<std::size_t>(k)] = (level.A * x - level.b).squaredNorm();
  }
  result_.x = x;
  result_.status = status;
  result_.iterations = settings_.max_iterations - iterations_left;
  have_warm_ = true;
  return result_;
}

template <int N>
bool BasicSolver<N>::solveLevel(const Problem& p, const Level& level, ActiveSet& active,
                                Vector& x, int& iterations_left) {
  const Eigen::Index m = level.A.rows();
  const Eigen::Index r = E_.rows();
  const double mu = level.damping;
  const double scale = 1.0 + level.A.norm() * (level.A.norm() * x.norm() + level.b.norm());

  std::array<int, N> free_index{};
  Small<N> Et;         // E restricted to the free variables, transposed (f × r)
  Small<N> Z;          // orthonormal basis of its nullspace (f × d)
  Stack<N> M;          // [A_F Z; μ Z]
  StackVector<N> rhs;  // [b − A x; −μ x_F]
  Eigen::ColPivHouseholderQR<Small<N>> nullspace_qr(N, N);
  nullspace_qr.setThreshold(settings_.rank_tolerance);
  Eigen::ColPivHouseholderQR<Stack<N>> lsq(kMaxRows + N, N);
  lsq.setThreshold(settings_.rank_tolerance);
  SmallVector<N> y;

  while (iterations_left > 0) {
    --iterations_left;
    int f = 0;
    for (int i = 0; i < N; ++i) {
      if (active[static_cast<std::size_t>(i)] == 0) free_index[static_cast<std::size_t>(f++)] = i;
    }

    // Step: the best move of the free variables that keeps E x fixed.
    Vector step = Vector::Zero();
    int rank = 0;
    if (f > 0) {
      Et.resize(f, r);
      for (int j = 0; j < f; ++j) Et.row(j) = E_.col(free_index[static_cast<std::size_t>(j)]).transpose();
      if (r > 0) {
        nullspace_qr.compute(Et);
        rank = static_cast<int>(nullspace_qr.rank());
        Z = Small<N>(nullspace_qr.householderQ()).rightCols(f - rank);
      } else {
        Z.setIdentity(f, f);
      }
      const int d = f - rank;
      if (d > 0) {
        M.resize(m + (mu > 0.0 ? f : 0), d);
        rhs.resize(M.rows());
        // A_F Z, accumulated over the free columns of A.
        M.topRows(m).setZero();
        for (int j = 0; j < f; ++j) {
          M.topRows(m).noalias() += level.A.col(free_index[static_cast<std::size_t>(j)]) * Z.row(j);
        }
        rhs.head(m) = level.b - level.A * x;
        if (mu > 0.0) {
          // Rows μ x_i of the damped variables (the others get zero rows).
          for (int j = 0; j < f; ++j) {
            const int i = free_index[static_cast<std::size_t>(j)];
            const double weight = i < p.damped ? mu : 0.0;
            M.row(m + j) = weight * Z.row(j);
            rhs(m + j) = -weight * x(i);
          }
        }
        lsq.compute(M);
        minimumNormSolve(lsq, rhs, y);
        const SmallVector<N> step_free = Z * y;
        for (int j = 0; j < f; ++j) step(free_index[static_cast<std::size_t>(j)]) = step_free(j);
      }
    }

    if (step.cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + x.cwiseAbs().maxCoeff())) {
      // Stationary on the working set: release the bound whose multiplier has the wrong sign.
      Vector gradient = level.A.transpose() * (level.A * x - level.b);
      if (mu > 0.0) gradient.head(p.damped) += mu * mu * x.head(p.damped);
      Vector lambda = gradient;
      if (r > 0 && f > 0 && rank > 0) {
        SmallVector<N> gradient_free(f);
        for (int j = 0; j < f; ++j) gradient_free(j) = gradient(free_index[static_cast<std::size_t>(j)]);
        const SmallVector<N> eq_multipliers = nullspace_qr.solve(gradient_free);
        lambda.noalias() -= E_.transpose() * eq_multipliers;
      } else if (r > 0 && f == 0) {
        // Everything is held: the equalities' multipliers from all variables at once.
        const SmallVector<N> eq_multipliers = E_.transpose().colPivHouseholderQr().solve(gradient);
        lambda.noalias() -= E_.transpose() * eq_multipliers;
      }
      int release = -1;
      double worst = 1e-10 * scale;
      for (int i = 0; i < N; ++i) {
        const signed char s = active[static_cast<std::size_t>(i)];
        if (s == 0 || p.lower(i) == p.upper(i)) continue;
        // At a lower bound the objective must not fall when x_i rises (λ ≥ 0), at an upper
        // bound when it falls (λ ≤ 0).
        const double wrong = s < 0 ? -lambda(i) : lambda(i);
        if (wrong > worst) {
          worst = wrong;
          release = i;
        }
      }
      if (release < 0) return true;
      active[static_cast<std::size_t>(release)] = 0;
      continue;
    }

    // Go as far along the step as the bounds allow.
    double alpha = 1.0;
    int blocking = -1;
    for (int j = 0; j < f; ++j) {
      const int i = free_index[static_cast<std::size_t>(j)];
      if (step(i) > 0.0 && x(i) + step(i) > p.upper(i)) {
        const double t = (p.upper(i) - x(i)) / step(i);
        if (t < alpha) alpha = t, blocking = i;
      } else if (step(i) < 0.0 && x(i) + step(i) < p.lower(i)) {
        const double t = (p.lower(i) - x(i)) / step(i);
        if (t < alpha) alpha = t, blocking = i;
      }
    }
    x += std::max(alpha, 0.0) * step;
    if (blocking >= 0) {
      const auto b = static_cast<std::size_t>(blocking);
      active[b] = step(blocking) > 0.0 ? 1 : -1;
      x(blocking) = active[b] > 0 ? p.upper(blocking) : p.lower(blocking);
    }
    x = clip(x, p);  // rounding must never leave the box
  }
  return false;
}

template <int N>
void BasicSolver<N>::appendEqualities(const Level& level) {
  // Orthonormal rows spanning the row spaces of every level so far: later levels keep A x
  // (and so the objective) of all of them.
  const Eigen::Index r = E_.rows();
  const Eigen::Index m = level.A.rows();
  if (m == 0 || r == N) return;
  Span<N> span(N, r + m);
  span.leftCols(r) = E_.transpose();
  span.rightCols(m) = level.A.transpose();
  Eigen::ColPivHouseholderQR<Span<N>> qr(span.rows(), span.cols());
  qr.setThreshold(settings_.rank_tolerance);
  qr.compute(span);
  const Eigen::Index rank = qr.rank();
  const Small<N> Q = qr.householderQ();
  E_ = Q.leftCols(rank).transpose();
}

template class BasicSolver<kVars>;
template class BasicSolver<kVars + kMaxGeneralRows>;

}  // namespace teleloco::hqp
