#include "tests/control/hqp/hqp_reference.h"

#include <Eigen/SVD>
#include <limits>

namespace teleloco::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Bound and equality slack accepted: rounding only, so that no pattern can buy a better level by
// bending a higher one or a bound.
constexpr double kFeasible = 1e-12;

/// Minimum-norm least-squares solution and nullspace basis of M by SVD; singular values below
/// `cutoff` times the largest count as zero.
void leastSquares(const MatrixXd& M, const VectorXd& rhs, double cutoff, VectorXd& solution,
                  MatrixXd& nullspace) {
  const Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VectorXd& s = svd.singularValues();
  const double cut = s.size() > 0 ? cutoff * std::max(s(0), 1e-300) : 0.0;
  int rank = 0;
  while (rank < s.size() && s(rank) > cut) ++rank;
  const VectorXd Utb = svd.matrixU().leftCols(rank).transpose() * rhs;
  solution = svd.matrixV().leftCols(rank) * Utb.cwiseQuotient(s.head(rank));
  nullspace = svd.matrixV().rightCols(M.cols() - rank);
}

/// Choices of a pattern, per variable (then per general row): free / inactive, at the lower
/// bound (lo), at the upper bound (hi); open while the search has not decided it (the
/// minimiser then treats it as free / inactive).
enum Choice : int { kOpen, kFree, kLower, kUpper };

/// The enumeration of one level: every pattern over the `used` variables and the general rows,
/// each solved as an equality-constrained least-squares problem, the best feasible one kept.
class LevelSearch {
 public:
  LevelSearch(const hqp::ConstrainedProblem& cp, int used, const MatrixXd& E, const VectorXd& e,
              const hqp::Level& level, const ReferenceOptions& options)
      : p_(cp.problem), C_(cp.C), lo_(cp.lo), hi_(cp.hi), used_(used), E_(E), e_(e),
        A_(level.A), b_(level.b), mu_(level.damping), options_(options),
        tie_(1e-28 * (1.0 + b_.squaredNorm())),
        choices_(static_cast<std::size_t>(used + C_.rows()), kOpen) {}

  /// The level's optimum over all patterns; false if no pattern is feasible.
  bool run(VectorXd& x_best) {
    Candidate root;
    if (!evaluate(root)) return false;
    visit(root);
    if (!std::isfinite(best_)) return false;
    x_best = best_x_;
    return true;
  }

 private:
  struct Candidate {
    VectorXd x;
    double value = 0.0;
  };

  // The least-squares minimiser of the current pattern: decided variables fixed, decided rows
  // held, everything undecided free (variables) or ignored (rows). With nothing undecided this
  // is the pattern's own candidate; otherwise its value bounds every pattern below it from
  // below (they only add equalities), which is what pruning uses. False if the equalities of
  // the higher levels and the held rows cannot hold.
  bool evaluate(Candidate& out) const {
    const int n = hqp::kVars;
    std::vector<int> free;
    VectorXd x = VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      const Choice c = i < used_ ? choices_[static_cast<std::size_t>(i)] : kLower;
      if (c == kOpen || c == kFree) free.push_back(i);
      else x(i) = c == kLower ? p_.lower(i) : p_.upper(i);
    }
    std::vector<int> held;
    for (int g = 0; g < C_.rows(); ++g) {
      const Choice c = choices_[static_cast<std::size_t>(used_ + g)];
      if (c == kLower || c == kUpper) held.push_back(g);
    }
    const int h = static_cast<int>(held.size());
    MatrixXd E_all(E_.rows() + h, n);
    VectorXd e_all(E_.rows() + h);
    E_all.topRows(E_.rows()) = E_;
    e_all.head(E_.rows()) = e_;
    for (int j = 0; j < h; ++j) {
      const int g = held[static_cast<std::size_t>(j)];
      E_all.row(E_.rows() + j) = C_.row(g);
      e_all(E_.rows() + j) = choices_[static_cast<std::size_t>(used_ + g)] == kLower ? lo_(g) : hi_(g);
    }
    const int f = static_cast<int>(free.size());
    MatrixXd A_F(A_.rows(), f), E_F(E_all.rows(), f);
    for (int j = 0; j < f; ++j) {
      A_F.col(j) = A_.col(free[static_cast<std::size_t>(j)]);
      E_F.col(j) = E_all.col(free[static_cast<std::size_t>(j)]);
    }
    const VectorXd e_free = e_all - E_all * x;
    VectorXd x0;
    MatrixXd N;
    if (E_all.rows() > 0 && f > 0) {
      leastSquares(E_F, e_free, options_.rank_cutoff, x0, N);
    } else {
      x0 = VectorXd::Zero(f);
      N = MatrixXd::Identity(f, f);
    }
    if ((E_F * x0 - e_free).norm() > kFeasible * (1.0 + e_all.norm())) return false;
    // This level's objective over x0 + N y (with damping rows μ x_F).
    const VectorXd r = b_ - A_ * x - A_F * x0;
    MatrixXd M(A_.rows() + (mu_ > 0 ? f : 0), N.cols());
    VectorXd rhs(M.rows());
    M.topRows(A_.rows()) = A_F * N;
    rhs.head(A_.rows()) = r;
    if (mu_ > 0) {
      M.bottomRows(f) = mu_ * N;
      rhs.tail(f) = -mu_ * x0;
    }
    VectorXd y = VectorXd::Zero(N.cols());
    if (N.cols() > 0) {
      MatrixXd unused_null;
      leastSquares(M, rhs, options_.rank_cutoff, y, unused_null);
    }
    const VectorXd x_F = x0 + N * y;
    for (int j = 0; j < f; ++j) x(free[static_cast<std::size_t>(j)]) = x_F(j);
    out.value = (A_ * x - b_).squaredNorm() + mu_ * mu_ * x.squaredNorm();
    out.x = x;
    return true;
  }

  // By how much x breaks choice j's bounds (a variable's box, a general row's lo/hi), signed:
  // negative below the lower one, positive above the upper one.
  double violation(std::size_t j, const VectorXd& x) const {
    const int i = static_cast<int>(j);
    const bool is_variable = i < used_;
    const double v = is_variable ? x(i) : C_.row(i - used_).dot(x);
    const double lo = is_variable ? p_.lower(i) : lo_(i - used_);
    const double hi = is_variable ? p_.upper(i) : hi_(i - used_);
    return v < lo ? v - lo : (v > hi ? v - hi : 0.0);
  }

  // Every bound and general row holds (the unused variables are pinned where they are put).
  bool withinBounds(const VectorXd& x) const {
    for (std::size_t j = 0; j < choices_.size(); ++j) {
      if (std::abs(violation(j, x)) > kFeasible) return false;
    }
    return true;
  }

  // Depth-first over the open choices, `node` being the minimiser with every open choice free.
  // Branching on the choice whose bound the minimiser breaks most finds a good feasible pattern
  // early, which is what lets the bound prune.
  void visit(const Candidate& node) {
    // Nothing below can be better by more than rounding (values of patterns that tie, as all do
    // where a level is reachable, differ by rounding alone).
    if (options_.prune && node.value >= best_ - (1e-14 * best_ + tie_)) return;
    const bool feasible = withinBounds(node.x);
    if (feasible && node.value < best_) {
      best_ = node.value;
      best_x_ = node.x;
    }
    if (options_.prune && feasible) return;  // every pattern below only adds equalities
    std::size_t pick = choices_.size();
    double worst = 0.0;
    for (std::size_t j = 0; j < choices_.size(); ++j) {
      if (choices_[j] != kOpen) continue;
      const double v = std::abs(violation(j, node.x));
      if (pick == choices_.size() || v > worst) pick = j, worst = v;
    }
    if (pick == choices_.size()) return;  // a full pattern
    const Choice first = violation(pick, node.x) > 0.0 ? kUpper : kLower;
    for (const Choice c : {first, first == kUpper ? kLower : kUpper, kFree}) {
      choices_[pick] = c;
      if (c == kFree) {
        visit(node);  // the same problem as this node
        continue;
      }
      Candidate child;
      if (evaluate(child)) visit(child);
    }
    choices_[pick] = kOpen;
  }

  const hqp::Problem& p_;
  const MatrixXd C_;
  const VectorXd lo_, hi_;
  const int used_;
  const MatrixXd& E_;
  const VectorXd& e_;
  const MatrixXd A_;
  const VectorXd b_;
  const double mu_;
  const ReferenceOptions options_;
  const double tie_;  // rounding in a value near zero
  std::vector<Choice> choices_;
  double best_ = std::numeric_limits<double>::infinity();
  VectorXd best_x_;
};

}  // namespace

ReferenceSolution solveByEnumeration(const hqp::Problem& p, int used,
                                     const ReferenceOptions& options) {
  hqp::ConstrainedProblem cp;
  cp.problem = p;
  return solveByEnumeration(cp, used, options);
}

ReferenceSolution solveByEnumeration(const hqp::ConstrainedProblem& cp, int used,
                                     const ReferenceOptions& options) {
  const hqp::Problem& p = cp.problem;
  ReferenceSolution out;
  MatrixXd E(0, hqp::kVars);  // higher levels, kept at their optimum: E x = e
  VectorXd e(0);
  VectorXd x_best = p.lower.cwiseMax(0.0).cwiseMin(p.upper);
  for (int k = 0; k < p.level_count; ++k) {
    const hqp::Level& level = p.levels[static_cast<std::size_t>(k)];
    LevelSearch search(cp, used, E, e, level, options);
    if (!search.run(x_best)) {
      out.feasible = false;
      return out;
    }
    const MatrixXd A = level.A;
    out.objectives.push_back((A * x_best - level.b).squaredNorm());
    MatrixXd E_next(E.rows() + A.rows(), hqp::kVars);
    E_next << E, A;
    VectorXd e_next(e.size() + A.rows());
    e_next << e, A * x_best;
    E = E_next;
    e = e_next;
  }
  out.x = x_best;
  return out;
}

}  // namespace teleloco::test
