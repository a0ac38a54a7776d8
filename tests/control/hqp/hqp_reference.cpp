#include "tests/control/hqp/hqp_reference.h"

#include <Eigen/SVD>
#include <limits>

namespace teleloco::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kRank = 1e-10;      // singular values below this, relative, count as zero
constexpr double kFeasible = 1e-9;   // bound and equality slack accepted

struct Pattern {
  std::vector<int> free;
  VectorXd fixed_value;  // full length, set where fixed
};

/// Minimum-norm least-squares solution and nullspace basis of M by SVD.
void leastSquares(const MatrixXd& M, const VectorXd& rhs, VectorXd& solution, MatrixXd& nullspace) {
  const Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VectorXd& s = svd.singularValues();
  const double cut = s.size() > 0 ? kRank * std::max(s(0), 1e-300) : 0.0;
  int rank = 0;
  while (rank < s.size() && s(rank) > cut) ++rank;
  const VectorXd Utb = svd.matrixU().leftCols(rank).transpose() * rhs;
  solution = svd.matrixV().leftCols(rank) * Utb.cwiseQuotient(s.head(rank));
  nullspace = svd.matrixV().rightCols(M.cols() - rank);
}

}  // namespace

ReferenceSolution solveByEnumeration(const hqp::Problem& p, int used) {
  hqp::ConstrainedProblem cp;
  cp.problem = p;
  return solveByEnumeration(cp, used);
}

ReferenceSolution solveByEnumeration(const hqp::ConstrainedProblem& cp, int used) {
  const hqp::Problem& p = cp.problem;
  const int n = hqp::kVars;
  const MatrixXd C = cp.C;
  const VectorXd lo = cp.lo;
  const VectorXd hi = cp.hi;
  const int general = static_cast<int>(C.rows());
  ReferenceSolution out;
  MatrixXd E(0, n);
  VectorXd e(0);
  VectorXd x_best = p.lower.cwiseMax(0.0).cwiseMin(p.upper);

  int patterns = 1;
  for (int i = 0; i < used + general; ++i) patterns *= 3;

  for (int k = 0; k < p.level_count; ++k) {
    const hqp::Level& level = p.levels[static_cast<std::size_t>(k)];
    const MatrixXd A = level.A;
    const VectorXd b = level.b;
    const double mu = level.damping;
    double best = std::numeric_limits<double>::infinity();
    VectorXd best_x;
    for (int code = 0; code < patterns; ++code) {
      // Decode the pattern; unused variables are pinned.
      std::vector<int> free;
      VectorXd x = VectorXd::Zero(n);
      int c = code;
      for (int i = 0; i < n; ++i) {
        const int choice = i < used ? c % 3 : 1;
        if (i < used) c /= 3;
        if (i >= used) x(i) = p.lower(i);
        else if (choice == 0) free.push_back(i);
        else x(i) = choice == 1 ? p.lower(i) : p.upper(i);
      }
      // General rows held at lo or hi join the equalities.
      std::vector<int> held;
      std::vector<double> held_value;
      for (int g = 0; g < general; ++g) {
        const int choice = c % 3;
        c /= 3;
        if (choice == 0) continue;
        held.push_back(g);
        held_value.push_back(choice == 1 ? lo(g) : hi(g));
      }
      const int h = static_cast<int>(held.size());
      MatrixXd E_all(E.rows() + h, n);
      VectorXd e_all(E.rows() + h);
      E_all.topRows(E.rows()) = E;
      e_all.head(E.rows()) = e;
      for (int j = 0; j < h; ++j) {
        E_all.row(E.rows() + j) = C.row(held[j]);
        e_all(E.rows() + j) = held_value[j];
      }
      const int f = static_cast<int>(free.size());
      MatrixXd A_F(A.rows(), f), E_F(E_all.rows(), f);
      for (int j = 0; j < f; ++j) {
        A_F.col(j) = A.col(free[j]);
        E_F.col(j) = E_all.col(free[j]);
      }
      // Equalities (higher levels, held rows) on the free variables.
      const VectorXd e_free = e_all - E_all * x;
      VectorXd x0;
      MatrixXd N;
      if (E_all.rows() > 0 && f > 0) {
        leastSquares(E_F, e_free, x0, N);
      } else {
        x0 = VectorXd::Zero(f);
        N = MatrixXd::Identity(f, f);
      }
      if ((E_F * x0 - e_free).norm() > kFeasible * (1.0 + e_all.norm())) continue;
      // This level's objective over x0 + N y (with damping rows μ x_F).
      const VectorXd r = b - A * x - A_F * x0;
      MatrixXd M(A.rows() + (mu > 0 ? f : 0), N.cols());
      VectorXd rhs(M.rows());
      M.topRows(A.rows()) = A_F * N;
      rhs.head(A.rows()) = r;
      if (mu > 0) {
        M.bottomRows(f) = mu * N;
        rhs.tail(f) = -mu * x0;
      }
      VectorXd y;
      MatrixXd unused_null;
      if (N.cols() > 0) {
        leastSquares(M, rhs, y, unused_null);
      } else {
        y = VectorXd::Zero(0);
      }
      const VectorXd x_F = x0 + N * y;
      for (int j = 0; j < f; ++j) x(free[j]) = x_F(j);
      if (((x - p.lower).array() < -kFeasible).any() || ((p.upper - x).array() < -kFeasible).any()) {
        continue;
      }
      if (general > 0) {
        const VectorXd Cx = C * x;
        if (((Cx - lo).array() < -kFeasible).any() || ((hi - Cx).array() < -kFeasible).any()) continue;
      }
      const double value = (A * x - b).squaredNorm() + mu * mu * x.squaredNorm();
      if (value < best) {
        best = value;
        best_x = x;
      }
    }
    if (!std::isfinite(best)) {
      out.feasible = false;
      return out;
    }
    x_best = best_x;
    out.objectives.push_back((A * x_best - b).squaredNorm());
    // Lower levels keep A x at this optimum.
    MatrixXd E_next(E.rows() + A.rows(), n);
    E_next << E, A;
    VectorXd e_next(e.size() + b.size());
    e_next << e, A * x_best;
    E = E_next;
    e = e_next;
  }
  out.x = x_best;
  return out;
}

}  // namespace teleloco::test
