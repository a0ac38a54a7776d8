// The strict-priority solver against the enumeration reference, and its properties.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "control/hqp/small_qr.h"
#include "control/hqp/solver.h"
#include "tests/control/hqp/hqp_reference.h"
#include "tests/support/alloc_guard.h"

namespace teleloco::hqp {
namespace {

struct Generator {
  std::mt19937_64 rng;
  explicit Generator(unsigned seed) : rng(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
  Eigen::MatrixXd matrix(int rows, int cols) {
    Eigen::MatrixXd M(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) M(i, j) = uniform(-1, 1);
    return M;
  }

  /// A random hierarchy over `used` variables (the rest pinned at 0): rank-deficient tasks,
  /// unreachable targets, tight and offset bounds, weighted tasks sharing a level, damping.
  Problem problem(int used) {
    Problem p;
    for (int i = 0; i < kVars; ++i) {
      if (i >= used) {
        p.lower(i) = p.upper(i) = 0.0;
        continue;
      }
      switch (integer(0, 3)) {
        case 0: p.lower(i) = -uniform(0.05, 1); p.upper(i) = uniform(0.05, 1); break;
        case 1: p.lower(i) = uniform(0.1, 0.4); p.upper(i) = p.lower(i) + uniform(0.01, 0.5); break;
        case 2: p.lower(i) = -10; p.upper(i) = 10; break;
        default: p.lower(i) = p.upper(i) = uniform(-0.5, 0.5); break;  // pinned
      }
    }
    p.clearLevels();
    const int levels = integer(1, 3);
    for (int k = 0; k < levels; ++k) {
      const int tasks = integer(1, 2);
      for (int t = 0; t < tasks; ++t) {
        const int rows = integer(1, std::max(1, used));
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, kVars);
        const int rank = integer(0, 3) == 0 ? integer(1, std::max(1, std::min(rows, used) - 1))
                                            : std::min(rows, used);
        A.leftCols(used) = matrix(rows, rank) * matrix(rank, used);
        const double reach = integer(0, 2) == 0 ? 5.0 : 0.5;  // unreachable targets too
        Eigen::VectorXd b = reach * matrix(rows, 1);
        EXPECT_TRUE(p.addTask(k, A, b, integer(0, 1) ? 1.0 : uniform(0.1, 10)));
      }
      if (integer(0, 4) == 0) p.levels[static_cast<std::size_t>(k)].damping = uniform(0.01, 0.3);
    }
    return p;
  }
};

/// The structure the Panda has near its symmetric poses: a higher level that fixes variable
/// `held` exactly, or to `delta` (its rows mixed, so that no row is a unit vector), with a target
/// beyond the variable's upper bound, so that the variable is held there; the lower levels then
/// want to move along the higher level's nullspace, whose entries on `held` are `delta`. Every
/// variable in use is left free to move (none pinned).
Problem heldByAHigherLevel(Generator& g, int used, int held, double delta) {
  Problem p = g.problem(used);
  for (int i = 0; i < used; ++i) {
    if (p.lower(i) == p.upper(i)) p.upper(i) = p.lower(i) + g.uniform(0.05, 0.5);  // unpin
  }
  const int extra = g.integer(0, used - 2);  // other directions the level fixes
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(1 + extra, kVars);
  rows(0, held) = 1.0;
  for (int j = 0; j < used; ++j) {
    if (j != held) rows(0, j) = delta * g.uniform(-1, 1);
  }
  if (extra > 0) rows.block(1, 0, extra, used) = g.matrix(extra, used);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kVars, 1> target(1 + extra);
  target(0) = p.upper(held) + g.uniform(0.1, 1.0);  // beyond the bound: held there
  target.tail(extra) = 0.3 * g.matrix(extra, 1);
  const Eigen::MatrixXd mix = g.matrix(1 + extra, 1 + extra) +
                              3.0 * Eigen::MatrixXd::Identity(1 + extra, 1 + extra);
  Problem out = p;
  out.clearLevels();
  EXPECT_TRUE(out.addTask(0, mix * rows, mix * target));
  for (int k = 0; k < std::min(p.level_count, kMaxLevels - 1); ++k) {
    const Level& level = p.levels[static_cast<std::size_t>(k)];
    EXPECT_TRUE(out.addTask(k + 1, level.A, level.b));
    out.levels[static_cast<std::size_t>(k + 1)].damping = level.damping;
  }
  return out;
}

/// The same through a general row: lo ≤ c x ≤ hi with c = e_held + delta·w, and a top level that
/// pushes x_held (exactly) beyond hi, so that the row is held at hi and its slack is fixed by the
/// levels above to within delta.
ConstrainedProblem rowHeldByAHigherLevel(Generator& g, int used, int held, double delta) {
  ConstrainedProblem cp;
  cp.problem = heldByAHigherLevel(g, used, held, 0.0);
  Problem& p = cp.problem;
  p.upper(held) += 1.0;  // the row, not the bound, is what holds x_held
  // No variable at a bound beside it either: a held variable's row would set the scale too.
  for (int i = 0; i < used; ++i) {
    if (i != held) p.lower(i) = -10.0, p.upper(i) = 10.0;
  }
  // Every slack in use (none pinned, for the reason given above): the other rows are loose.
  cp.C.setZero(kMaxGeneralRows, kVars);
  cp.C.block(1, 0, kMaxGeneralRows - 1, used) = g.matrix(kMaxGeneralRows - 1, used);
  cp.lo.setConstant(kMaxGeneralRows, -100.0);
  cp.hi.setConstant(kMaxGeneralRows, 100.0);
  cp.C(0, held) = 1.0;
  for (int j = 0; j < used; ++j) {
    if (j != held) cp.C(0, j) = delta * g.uniform(-1, 1);
  }
  cp.lo(0) = p.lower(held);
  cp.hi(0) = p.upper(held) - 1.0;
  return cp;
}

double nearZero(Generator& g) {
  static const double kDeltas[] = {0.0, 1e-14, 1e-15, 1e-16, 1e-17};
  return kDeltas[g.integer(0, 4)];
}

/// General rows around a random point inside the bounds (so they can hold), some of them equalities.
ConstrainedProblem withGeneralRows(Generator& g, const Problem& p, int used) {
  ConstrainedProblem cp;
  cp.problem = p;
  const int rows = g.integer(1, 2);
  Vector inside;
  for (int i = 0; i < kVars; ++i) inside(i) = g.uniform(p.lower(i), p.upper(i));
  cp.C.setZero(rows, kVars);
  cp.C.leftCols(used) = g.matrix(rows, used);
  cp.lo.resize(rows);
  cp.hi.resize(rows);
  for (int j = 0; j < rows; ++j) {
    const double at = cp.C.row(j).dot(inside);
    const bool equality = g.integer(0, 3) == 0;
    cp.lo(j) = equality ? at : at - g.uniform(0.0, 0.3);
    cp.hi(j) = equality ? at : at + g.uniform(0.0, 0.3);
  }
  return cp;
}

template <typename P>
void expectMatchesReference(const P& p, int used, const Result& r, int instance) {
  const test::ReferenceSolution ref = test::solveByEnumeration(p, used);
  ASSERT_TRUE(ref.feasible);
  ASSERT_EQ(r.status, Status::kOk) << "instance " << instance;
  const int levels = static_cast<int>(ref.objectives.size());
  for (int k = 0; k < levels; ++k) {
    const double f_ref = ref.objectives[static_cast<std::size_t>(k)];
    const double f = r.objectives[static_cast<std::size_t>(k)];
    ASSERT_NEAR(f, f_ref, 1e-8 * std::max(1.0, f_ref))
        << "instance " << instance << " level " << k << "\nsolver x " << r.x.transpose()
        << "\nreference x " << ref.x.transpose();
  }
}

TEST(HqpSolver, MatchesTheEnumerationReferenceOnSmallRandomHierarchies) {
  Generator g(1);
  Solver solver;
  for (int instance = 0; instance < 3000; ++instance) {
    const int used = g.integer(1, 4);
    const Problem p = g.problem(used);
    solver.reset();
    const Result& r = solver.solve(p);
    expectMatchesReference(p, used, r, instance);
    ASSERT_TRUE(((r.x - p.lower).array() >= 0).all() && ((p.upper - r.x).array() >= 0).all());
  }
}

TEST(HqpSolver, MatchesTheEnumerationReferenceOnSevenVariables) {
  Generator g(2);
  Solver solver;
  for (int instance = 0; instance < 60; ++instance) {
    const Problem p = g.problem(kVars);
    solver.reset();
    expectMatchesReference(p, kVars, solver.solve(p), instance);
  }
}

// The top level the paper's stack has: one 6-row task over all seven variables (narrowNullspace
// factorises it at a fixed size), full rank or not, above random lower levels.
TEST(HqpSolver, MatchesTheEnumerationReferenceUnderAPoseShapedTopLevel) {
  Generator g(3);
  Solver solver;
  for (int instance = 0; instance < 60; ++instance) {
    const Problem lower = g.problem(kVars);
    Problem p = lower;
    p.clearLevels();
    const int rank = instance % 4 == 0 ? g.integer(1, 5) : 6;
    const Eigen::MatrixXd A = g.matrix(6, rank) * g.matrix(rank, kVars);
    ASSERT_TRUE(p.addTask(0, A, Eigen::VectorXd(0.5 * g.matrix(6, 1))));
    for (int k = 0; k < std::min(lower.level_count, kMaxLevels - 1); ++k) {
      const Level& level = lower.levels[static_cast<std::size_t>(k)];
      ASSERT_TRUE(p.addTask(k + 1, level.A, level.b));
      p.levels[static_cast<std::size_t>(k + 1)].damping = level.damping;
    }
    solver.reset();
    expectMatchesReference(p, kVars, solver.solve(p), instance);
  }
}

// A top level of more rows than free directions with one variable held: its free columns have
// rank N − 1, but the held column is outside their span, so nothing is left to the lower level
// (a solver that took the free columns' rank for A's would let level 2 pull x_6 off its bound).
TEST(HqpSolver, AHeldVariableOutsideTheFreeColumnsSpanLeavesNoDirection) {
  Problem p;
  p.lower.setConstant(-10.0);
  p.upper.setConstant(10.0);
  p.upper(6) = 1.0;
  p.clearLevels();
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(kVars, kVars);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(kVars);
  b(6) = 5.0;  // beyond the bound: x_6 is held at 1
  ASSERT_TRUE(p.addTask(0, A, b));
  Problem alone = p;
  ASSERT_TRUE(p.addTask(1, Eigen::MatrixXd(Eigen::MatrixXd::Identity(kVars, kVars)), Eigen::VectorXd(Eigen::VectorXd::Zero(kVars))));
  Solver solver;
  const Result top = solver.solve(alone);
  solver.reset();
  const Result both = solver.solve(p);
  EXPECT_DOUBLE_EQ(both.x(6), 1.0);
  EXPECT_NEAR(both.objectives[0], top.objectives[0], 1e-12);
}

// The fixed-size QR is the run-time-size one: the same operations in the same order, so the
// same bits, on full-rank and rank-deficient 7 × 6 matrices.
TEST(SmallQr, AtAFixedSizeItGivesTheRunTimeSizesBits) {
  Generator g(4);
  for (int instance = 0; instance < 200; ++instance) {
    const int rank = g.integer(1, 6);
    const Eigen::MatrixXd a = g.matrix(kVars, rank) * g.matrix(rank, 6);
    SmallQr<kVars, 6, kVars, 6> fixed;
    SmallQr<kVars, kVars + kMaxRows> sized;
    fixed.compute(a);
    sized.compute(a);
    ASSERT_EQ(Eigen::MatrixXd(fixed.matrixQR()), Eigen::MatrixXd(sized.matrixQR())) << "instance " << instance;
    for (int j = 0; j < 6; ++j) ASSERT_EQ(fixed.permutation(j), sized.permutation(j));
    const Eigen::Index r = fixed.rank(1e-9);
    ASSERT_EQ(r, sized.rank(1e-9));
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kVars, kVars> c_fixed, c_sized;
    fixed.complement(r, c_fixed);
    sized.complement(r, c_sized);
    ASSERT_EQ(Eigen::MatrixXd(c_fixed), Eigen::MatrixXd(c_sized));
  }
}

TEST(HqpSolver, GeneralRowsAreHardForEveryLevel) {
  Generator g(7);
  ConstrainedSolver solver;
  for (int instance = 0; instance < 1000; ++instance) {
    const int used = g.integer(1, 3);
    const ConstrainedProblem cp = withGeneralRows(g, g.problem(used), used);
    solver.reset();
    const Result& r = solver.solve(cp);
    expectMatchesReference(cp, used, r, instance);
    const GeneralVector Cx = cp.C * r.x;
    ASSERT_TRUE(((Cx - cp.lo).array() >= -1e-9).all() && ((cp.hi - Cx).array() >= -1e-9).all());
  }
}

/// `instances` problems from make(g, held, delta), each solved cold and checked against the
/// reference. All seven variables are in use: no pinned variable sits in the working set beside
/// the held one (a pinned variable's row would give the held rows a scale of one, and hide a
/// relative rank rule).
template <typename SolverType, typename Make>
void expectHeldStructureSolved(unsigned seed, int instances, Make make) {
  Generator g(seed);
  SolverType solver;
  for (int instance = 0; instance < instances; ++instance) {
    const auto p = make(g, kVars, g.integer(0, kVars - 1), nearZero(g));
    solver.reset();
    expectMatchesReference(p, kVars, solver.solve(p), instance);
  }
}

TEST(HqpSolver, AVariableTheHigherLevelsFixAtItsBoundDoesNotBlockTheLowerLevels) {
  expectHeldStructureSolved<Solver>(8, 400, heldByAHigherLevel);
}

TEST(HqpSolver, AGeneralRowTheHigherLevelsFixAtItsBoundDoesNotBlockTheLowerLevels) {
  // Few instances: the reference enumerates 13 choices here (the old relative rule failed on 5
  // of the first 7).
  expectHeldStructureSolved<ConstrainedSolver>(9, 30, rowHeldByAHigherLevel);
}

TEST(HqpSolver, PruningDoesNotChangeTheReference) {
  Generator g(10);
  for (int instance = 0; instance < 300; ++instance) {
    const int used = g.integer(1, 4);
    const Problem p = instance % 2 ? g.problem(used)
                                   : heldByAHigherLevel(g, std::max(2, used), 0, nearZero(g));
    const int n = instance % 2 ? used : std::max(2, used);
    const test::ReferenceSolution pruned = test::solveByEnumeration(p, n);
    const test::ReferenceSolution all = test::solveByEnumeration(p, n, {1e-10, false});
    ASSERT_EQ(pruned.feasible, all.feasible);
    for (std::size_t k = 0; k < all.objectives.size(); ++k) {
      ASSERT_NEAR(pruned.objectives[k], all.objectives[k], 1e-9 * std::max(1.0, all.objectives[k]))
          << "instance " << instance << " level " << k;
    }
  }
}

TEST(HqpSolver, UnsatisfiableGeneralRowsAreReported) {
  ConstrainedProblem cp;
  cp.problem.lower.setConstant(-1.0);
  cp.problem.upper.setConstant(1.0);
  cp.problem.clearLevels();
  ASSERT_TRUE(cp.problem.addTask(0, Eigen::Matrix<double, kVars, kVars>::Identity(), Vector::Zero()));
  cp.C.setZero(1, kVars);
  cp.C(0, 0) = 1.0;
  cp.lo.setConstant(1, 5.0);
  cp.hi.setConstant(1, 6.0);
  ConstrainedSolver solver;
  const Result& r = solver.solve(cp);
  EXPECT_EQ(r.status, Status::kInfeasibleConstraints);
  EXPECT_DOUBLE_EQ(r.x(0), 1.0);  // as close to the row as the bounds allow
  cp.lo(0) = 7.0;  // lo > hi
  EXPECT_EQ(solver.solve(cp).status, Status::kInvalidBounds);
}

TEST(HqpSolver, WarmStartGivesTheColdAnswer) {
  Generator g(3);
  Solver warm;
  Solver cold;
  for (int instance = 0; instance < 2000; ++instance) {
    const Problem p = g.problem(g.integer(1, kVars));
    const Result& rw = warm.solve(p);
    cold.reset();
    const Result& rc = cold.solve(p);
    ASSERT_EQ(rw.status, Status::kOk);
    for (int k = 0; k < p.level_count; ++k) {
      const auto l = static_cast<std::size_t>(k);
      ASSERT_NEAR(rw.objectives[l], rc.objectives[l], 1e-9 * std::max(1.0, rc.objectives[l]));
    }
  }
}

TEST(HqpSolver, ALowerLevelNeverWorsensAHigherOne) {
  Generator g(4);
  Solver solver;
  for (int instance = 0; instance < 2000; ++instance) {
    Problem p = g.problem(g.integer(1, kVars));
    if (p.level_count < 2) continue;
    solver.reset();
    const Result full = solver.solve(p);
    p.level_count -= 1;
    solver.reset();
    const Result fewer = solver.solve(p);
    for (int k = 0; k < p.level_count; ++k) {
      const auto l = static_cast<std::size_t>(k);
      ASSERT_LE(full.objectives[l], fewer.objectives[l] + 1e-9 * std::max(1.0, fewer.objectives[l]));
    }
  }
}

TEST(HqpSolver, HonoursTheIterationCapWithAFeasiblePoint) {
  Generator g(5);
  int limited = 0;
  for (int instance = 0; instance < 500; ++instance) {
    Solver solver(Settings{2, 1e-9});
    const Problem p = g.problem(kVars);
    const Result& r = solver.solve(p);
    ASSERT_LE(r.iterations, 2);
    ASSERT_TRUE(((r.x - p.lower).array() >= 0).all() && ((p.upper - r.x).array() >= 0).all());
    if (r.status == Status::kIterationLimit) ++limited;
  }
  EXPECT_GT(limited, 0);  // the cap did bite on some instances
}

TEST(HqpSolver, RejectsInconsistentBoundsAndNonFiniteData) {
  Solver solver;
  Problem p;
  p.clearLevels();
  ASSERT_TRUE(p.addTask(0, Eigen::Matrix<double, 1, kVars>::Ones(), Eigen::Matrix<double, 1, 1>(1.0)));
  p.lower(2) = 0.5;
  p.upper(2) = 0.4;
  EXPECT_EQ(solver.solve(p).status, Status::kInvalidBounds);
  p.upper(2) = 0.6;
  p.levels[0].b(0) = std::nan("");
  const Result& r = solver.solve(p);
  EXPECT_EQ(r.status, Status::kInvalidProblem);
  EXPECT_TRUE(((r.x - p.lower).array() >= 0).all() && ((p.upper - r.x).array() >= 0).all());
}

// Found by fuzzing `teleloco hqp`: a damping of 1e306 squared to ∞ in the least-squares
// column norms and the answer came back NaN. Numbers beyond kMaxMagnitude are now refused, and
// at the limit the answer is finite.
TEST(HqpSolver, RefusesNumbersBeyondItsRangeAndSolvesAtTheLimit) {
  Solver solver;
  Problem p;
  p.clearLevels();
  ASSERT_TRUE(p.addTask(0, Eigen::Matrix<double, 3, kVars>::Identity(), Eigen::Vector3d(1.0, -1.0, 0.3)));
  ASSERT_TRUE(p.addTask(1, Eigen::Matrix<double, 1, kVars>::Ones(), Eigen::Matrix<double, 1, 1>(1.0)));
  const auto within_bounds = [&](const Vector& x) {
    return x.allFinite() && ((x - p.lower).array() >= 0).all() && ((p.upper - x).array() >= 0).all();
  };
  for (const double damping : {kMaxMagnitude, 1e50, 1.0}) {
    p.levels[0].damping = damping;
    const Result& r = solver.solve(p);
    EXPECT_EQ(r.status, Status::kOk) << damping;
    EXPECT_TRUE(within_bounds(r.x)) << damping << ": " << r.x.transpose();
  }
  p.levels[0].damping = kMaxMagnitude;  // μ² ‖x‖² dominates level 0: x stays at 0 there
  EXPECT_NEAR(solver.solve(p).x.head<3>().norm(), 0.0, 1e-12);

  p.levels[0].damping = 1e306;
  Result r = solver.solve(p);
  EXPECT_EQ(r.status, Status::kInvalidProblem);
  EXPECT_TRUE(within_bounds(r.x));
  p.levels[0].damping = 0.0;
  p.levels[1].A(0, 2) = 2 * kMaxMagnitude;
  EXPECT_EQ(solver.solve(p).status, Status::kInvalidProblem);
  p.levels[1].A(0, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solver.solve(p).status, Status::kInvalidProblem);
  p.levels[1].A(0, 2) = 1.0;
  p.levels[1].b(0) = -2 * kMaxMagnitude;
  EXPECT_EQ(solver.solve(p).status, Status::kInvalidProblem);
  p.levels[1].b(0) = 1.0;
  p.upper(4) = 2 * kMaxMagnitude;
  EXPECT_EQ(solver.solve(p).status, Status::kInvalidBounds);
  p.upper(4) = 1.0;
  EXPECT_EQ(solver.solve(p).status, Status::kOk);
}

TEST(HqpSolver, SolvesWithoutAllocating) {
  Generator g(6);
  std::vector<Problem> problems;
  for (int i = 0; i < 100; ++i) problems.push_back(g.problem(g.integer(1, kVars)));
  std::vector<ConstrainedProblem> constrained;
  for (int i = 0; i < 100; ++i) constrained.push_back(withGeneralRows(g, problems[static_cast<std::size_t>(i)], kVars));
  Solver solver;
  ConstrainedSolver constrained_solver;
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 100000; ++i) {
    const auto k = static_cast<std::size_t>(i % 100);
    checksum += solver.solve(problems[k]).x(0);
    if (i % 10 == 0) checksum += constrained_solver.solve(constrained[k]).x(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco::hqp
