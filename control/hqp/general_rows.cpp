#include "control/hqp/general_rows.h"

namespace teleloco::hqp {
namespace {
using Level0 = Eigen::Matrix<double, Eigen::Dynamic, kVars + kMaxGeneralRows, Eigen::RowMajor,
                             kMaxGeneralRows, kVars + kMaxGeneralRows>;
using GeneralSquare =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxGeneralRows, kMaxGeneralRows>;
}  // namespace

void ConstrainedSolver::reset() {
  solver_.reset();
  result_ = Result{};
}

const Result& ConstrainedSolver::solve(const ConstrainedProblem& cp) {
  const Problem& p = cp.problem;
  const Eigen::Index m = cp.C.rows();
  result_.iterations = 0;
  result_.objectives.fill(0.0);
  if (cp.lo.size() != m || cp.hi.size() != m || p.level_count > kMaxLevels) {
    result_.status = Status::kInvalidProblem;
    return result_;
  }
  if (!cp.lo.allFinite() || !cp.hi.allFinite() || (cp.lo.array() > cp.hi.array()).any()) {
    result_.status = Status::kInvalidBounds;
    return result_;
  }

  // Variables: x, then one slack per general row; unused slacks are pinned at zero.
  BasicProblem<kAugmented>& a = augmented_;
  a.clearLevels();
  a.lower.setZero();
  a.upper.setZero();
  a.lower.head<kVars>() = p.lower;
  a.upper.head<kVars>() = p.upper;
  a.lower.segment(kVars, m) = cp.lo;
  a.upper.segment(kVars, m) = cp.hi;
  const int first = m > 0 ? 1 : 0;
  if (m > 0) {
    Level0 rows;
    rows.setZero(m, kAugmented);
    rows.leftCols<kVars>() = cp.C;
    rows.block(0, kVars, m, m) = -GeneralSquare::Identity(m, m);
    (void)a.addTask(0, rows, GeneralVector::Zero(m));
  }
  for (int k = 0; k < p.level_count; ++k) {
    const Level& level = p.levels[static_cast<std::size_t>(k)];
    BasicLevel<kAugmented>& target = a.levels[static_cast<std::size_t>(k + first)];
    target.A.setZero(level.A.rows(), kAugmented);
    target.A.leftCols<kVars>() = level.A;
    target.b = level.b;
    target.damping = level.damping;
  }
  a.level_count = p.level_count + first;
  a.damped = kVars;

  const BasicResult<kAugmented>& r = solver_.solve(a);
  result_.status = r.status;
  result_.iterations = r.iterations;
  result_.x = r.x.head<kVars>();
  for (int k = 0; k < p.level_count; ++k) {
    result_.objectives[static_cast<std::size_t>(k)] =
        r.objectives[static_cast<std::size_t>(k + first)];
  }
  if (m > 0 && r.status == Status::kOk) {
    const GeneralVector Cx = cp.C * result_.x;
    const double violation =
        std::max((cp.lo - Cx).maxCoeff(), (Cx - cp.hi).maxCoeff());
    if (violation > 1e-9 * (1.0 + cp.C.norm() * (1.0 + result_.x.norm()))) {
      result_.status = Status::kInfeasibleConstraints;
    }
  }
  return result_;
}

}  // namespace teleloco::hqp
