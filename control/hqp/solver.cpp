#include "control/hqp/solver.h"

#include "control/hqp/general_rows.h"
#include "control/hqp/least_squares.h"

#include <algorithm>
#include <cmath>

namespace teleloco::hqp {
namespace {

// A pose task's rows: the top level of a stack that tracks a pose has this many, over all the
// variables (Z_ = I), so narrowNullspace factorises a fixed N × 6 there (4 % fewer
// instructions per tick of the paper's stack than at run-time size).
constexpr int kPoseRows = 6;

template <int N>
using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>;
template <int N>
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, N, 1>;
// A level's rows plus its damping rows.
template <int N>
using Stack = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows + N, N>;
template <int N>
using StackVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows + N, 1>;

// Every entry finite and at most kMaxMagnitude in magnitude (a NaN fails the comparison).
template <typename Derived>
bool entriesInRange(const Eigen::MatrixBase<Derived>& v) {
  return (v.array().abs() <= kMaxMagnitude).all();
}

template <int N>
bool inRange(const BasicProblem<N>& p) {
  for (int k = 0; k < p.level_count; ++k) {
    const BasicLevel<N>& l = p.levels[static_cast<std::size_t>(k)];
    if (!normInRange(l.A) || !normInRange(l.b) || !(l.damping >= 0.0 && l.damping <= kMaxMagnitude)) {
      return false;
    }
  }
  return true;
}

// The one direction of null(A) over all N variables, unit length, from the QR of A's free
// columns (A_F P = Q R, of rank N − 1; free_variable maps its columns to the variables). With
// every variable free, it is P [−R11⁻¹ r12; 1]; with one variable held (A_F square, invertible),
// it is −A_F⁻¹ a on the free variables and 1 on the held one, a being A's column there. Both
// back substitutions are backward stable: ‖A n‖ stays at rounding level relative to ‖A‖ ‖n‖
// however ill-conditioned R11 is (the residual δR u is at most ε ‖R‖ ‖u‖ ≤ ε ‖R‖ ‖n‖).
template <int N, typename Qr, typename Level>
void oneNullDirection(const Qr& qr, Eigen::Index rank, const Level& level,
                      const std::array<int, N>& free_variable, int held,
                      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, N, N>& direction) {
  direction.setZero(N, 1);
  const auto variable = [&](Eigen::Index qr_column) {
    return free_variable[static_cast<std::size_t>(qr.permutation(qr_column))];
  };
  StackVector<N> u;
  if (held < 0) {
    u = qr.matrixQR().col(rank).head(rank);  // r12
  } else {
    u = level.A.col(held);
    qr.applyQTranspose(rank, u);
  }
  qr.solveR(rank, u);
  const double scale = 1.0 / std::sqrt(1.0 + u.head(rank).squaredNorm());
  for (Eigen::Index j = 0; j < rank; ++j) direction(variable(j), 0) = -u(j) * scale;
  direction(held < 0 ? variable(rank) : held, 0) = scale;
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
  if (!entriesInRange(p.lower) || !entriesInRange(p.upper) || (p.lower.array() > p.upper.array()).any()) {
    result_.status = Status::kInvalidBounds;
    return result_;
  }
  if (p.level_count < 0 || p.level_count > kLevelSlots || !inRange(p)) {
    result_.status = Status::kInvalidProblem;
    result_.x = clip(result_.x, p);
    return result_;
  }

  // Start from the previous answer (or zero), inside the bounds; the bounds the first level
  // held last time are held again, at their new values (the box moves from tick to tick).
  Vector x = clip(have_warm_ ? result_.x : Vector::Zero(), p);
  ActiveSet active{};
  if (have_warm_) {
    active = warm_[0];
    for (int i = 0; i < N; ++i) {
      const signed char s = active[static_cast<std::size_t>(i)];
      if (s != 0) x(i) = s < 0 ? p.lower(i) : p.upper(i);
    }
  }
  Z_.setIdentity(N, N);
  z_is_identity_ = true;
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
    level_nullspace_known_ = false;
    if (Z_.cols() > 0 && status == Status::kOk) {
      if (!solveLevel(p, level, active, x, iterations_left)) status = Status::kIterationLimit;
    }
    warm_[level_index] = active;
    if (k + 1 < p.level_count) narrowNullspace(level);  // only lower levels need it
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
  const Eigen::Index dz = Z_.cols();
  const double mu = level.damping;
  // Rank is judged against the level's own scale, so that a task lying almost inside the
  // higher levels' row space does not turn rounding noise into a step.
  const double a_scale = std::max(level.A.cwiseAbs().maxCoeff(), mu);
  const double scale = 1.0 + level.A.norm() * (level.A.norm() * x.norm() + level.b.norm());

  std::array<int, N> held{};
  Small<N> held_rows;  // Z's rows of the held variables, transposed (dz × h)
  Basis Z;             // feasible directions: Z_ N_W, with N_W spanning null(held rows)
  Stack<N> M;          // [A Z; μ Z]
  StackVector<N> rhs;  // [b − A x; −μ x]
  SmallVector<N> y;
  SmallQr<N, N> held_qr;
  Eigen::Index held_rank = 0;
  SmallQr<kMaxRows + N, N> lsq;
  Small<N> free;  // N_W, in the coordinates of Z_
  // With Z_ = I (no level above has rows yet) the feasible directions are the free variables'
  // own unit vectors, orthonormal as they are: the held rows need no QR, A Z is A's free
  // columns, Z y a scatter, and a held bound's multiplier the gradient's entry. The top level
  // (the paper's pose task) is solved so; its answer is the same up to rounding.
  const bool coordinates = z_is_identity_;
  std::array<int, N> free_variable{};  // with coordinates: the free variables, in order

  // After an unblocked step the iterate is optimal on its working set: the next pass goes
  // straight to the multipliers, reusing that working set's factorisation.
  bool stationary = false;
  while (iterations_left > 0) {
    --iterations_left;
    int h = 0;
    for (int i = 0; i < N; ++i) {
      if (active[static_cast<std::size_t>(i)] != 0) held[static_cast<std::size_t>(h++)] = i;
    }

    Vector step = Vector::Zero();
    if (!stationary) {
      Eigen::Index d = dz;
      if (coordinates) {
        d = N - h;
        held_rank = h;
        int c = 0;
        for (int i = 0; i < N; ++i) {
          if (active[static_cast<std::size_t>(i)] == 0) free_variable[static_cast<std::size_t>(c++)] = i;
        }
      } else if (h == 0) {
        Z = Z_;
      } else {
        held_rows.resize(dz, h);
        for (int j = 0; j < h; ++j) held_rows.col(j) = Z_.row(held[static_cast<std::size_t>(j)]).transpose();
        held_qr.compute(held_rows);
        // Absolute, not relative to the largest pivot: Z_ is orthonormal, so a pivot is how far
        // that held variable can still move per unit step. A variable the higher levels fix to
        // 1e-16 must not take away a free direction (a relative test counts its lone row as
        // rank 1); dropping it moves it by at most τ per unit step, which the clip absorbs.
        held_rank = held_qr.rank(settings_.rank_tolerance);
        d = dz - held_rank;
        if (d > 0) {
          held_qr.complement(held_rank, free);
          toVariables(free, Z);
        }
      }
      if (d > 0) {
        const Eigen::Index damping_rows = mu > 0.0 ? N : 0;
        M.resize(m + damping_rows, d);
        rhs.resize(m + damping_rows);
        if (coordinates) {
          for (Eigen::Index c = 0; c < d; ++c) M.col(c).head(m) = level.A.col(free_variable[static_cast<std::size_t>(c)]);
        } else {
          M.topRows(m).noalias() = level.A * Z;
        }
        rhs.head(m) = level.b - level.A * x;
        if (mu > 0.0) {
          // Rows μ x_i of the damped variables (the others get zero rows).
          for (int i = 0; i < N; ++i) {
            const double weight = i < p.damped ? mu : 0.0;
            if (coordinates) {
              M.row(m + i).setZero();
            } else {
              M.row(m + i) = weight * Z.row(i);
            }
            rhs(m + i) = -weight * x(i);
          }
          if (coordinates) {
            for (Eigen::Index c = 0; c < d; ++c) {
              const int i = free_variable[static_cast<std::size_t>(c)];
              M(m + i, c) = i < p.damped ? mu : 0.0;
            }
          }
        }
        lsq.compute(M);
        const Eigen::Index rank = lsq.rank(settings_.rank_tolerance * a_scale);
        minimumNormSolve(lsq, rank, rhs, y);
        // With every variable free, rank N − 1 leaves null(A) one direction; with one held, only
        // if A's free columns are square (m = N − 1) and invertible: then the held column is in
        // their range, and rank A = N − 1 too (with more rows it need not be, and null(A) may
        // be empty).
        const bool one_direction = rank == N - 1 && (h == 0 || (h == 1 && m == rank));
        if (coordinates && mu == 0.0 && one_direction && !level_nullspace_known_) {
          // M is A's free columns alone, ranked on narrowNullspace's threshold (a_scale is A's
          // largest coefficient when μ = 0): its factorisation gives the level's nullspace too.
          oneNullDirection<N>(lsq, rank, level, free_variable, h == 1 ? held[0] : -1, level_nullspace_);
          level_nullspace_known_ = true;
        }
        if (coordinates) {
          for (Eigen::Index c = 0; c < d; ++c) step(free_variable[static_cast<std::size_t>(c)]) = y(c);
        } else {
          step.noalias() = Z * y;
        }
        for (int j = 0; j < h; ++j) step(held[static_cast<std::size_t>(j)]) = 0.0;  // rounding
      }
    }

    if (stationary || step.cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + x.cwiseAbs().maxCoeff())) {
      stationary = false;
      if (h == 0) return true;
      // Multipliers of the held bounds: the gradient's part along the free directions of the
      // higher levels must come from them alone, Zᵀ g = (Z_W)ᵀ λ_W.
      Vector gradient = level.A.transpose() * (level.A * x - level.b);
      if (mu > 0.0) gradient.head(p.damped) += mu * mu * x.head(p.damped);
      SmallVector<N> lambda;
      if (coordinates) {
        // Z_ = I and each held row is a unit vector: λ_j is the gradient's entry.
        lambda.resize(h);
        for (int j = 0; j < h; ++j) lambda(j) = gradient(held[static_cast<std::size_t>(j)]);
      } else {
        const SmallVector<N> projected = Z_.transpose() * gradient;
        held_qr.solve(held_rank, projected, lambda);
      }
      int release = -1;
      double worst = 1e-10 * scale;
      for (int j = 0; j < h; ++j) {
        const int i = held[static_cast<std::size_t>(j)];
        if (p.lower(i) == p.upper(i)) continue;
        // At a lower bound the objective must not fall when x_i rises (λ ≥ 0), at an upper
        // bound when it falls (λ ≤ 0).
        const double wrong = active[static_cast<std::size_t>(i)] < 0 ? -lambda(j) : lambda(j);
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
    for (int i = 0; i < N; ++i) {
      if (active[static_cast<std::size_t>(i)] != 0) continue;
      if (step(i) > 0.0 && x(i) + step(i) > p.upper(i)) {
        const double t = (p.upper(i) - x(i)) / step(i);
        if (t < alpha) alpha = t, blocking = i;
      } else if (step(i) < 0.0 && x(i) + step(i) < p.lower(i)) {
        const double t = (p.lower(i) - x(i)) / step(i);
        if (t < alpha) alpha = t, blocking = i;
      }
    }
    x += std::max(alpha, 0.0) * step;
    stationary = blocking < 0;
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
void BasicSolver<N>::narrowNullspace(const Level& level) {
  // Lower levels may only move along directions that leave this level's A x unchanged.
  const Eigen::Index m = level.A.rows();
  const Eigen::Index dz = Z_.cols();
  if (m == 0 || dz == 0) return;
  if (level_nullspace_known_) {  // found while solving the level (oneNullDirection)
    Z_ = level_nullspace_;
    z_is_identity_ = false;
    return;
  }
  const double threshold = settings_.rank_tolerance * level.A.cwiseAbs().maxCoeff();
  if (dz == 1) {
    // One direction left: the level's rows either move along it (then none is left; the QR of
    // the 1 × m row (A Z)ᵀ has |R₀₀| = its largest entry) or they do not.
    double largest = 0.0;
    for (Eigen::Index r = 0; r < m; ++r) largest = std::max(largest, std::abs(level.A.row(r).dot(Z_.col(0))));
    if (largest > threshold) {
      Z_.resize(N, 0);
      z_is_identity_ = false;
    }
    return;
  }
  // The directions of Z_ orthogonal to this level's rows (in Z_'s coordinates), from the QR of
  // the rows transposed; none narrowed if the rows are numerically zero.
  Small<N> free;
  const auto complementOfRows = [&](auto& qr, const auto& rows_transposed) {
    qr.compute(rows_transposed);
    const Eigen::Index rank = qr.rank(threshold);
    if (rank > 0) qr.complement(rank, free);
    return rank > 0;
  };
  bool narrows = false;
  if (z_is_identity_ && m == kPoseRows) {
    SmallQr<N, kPoseRows, N, kPoseRows> qr;  // the top level's usual shape, at a fixed size
    narrows = complementOfRows(qr, level.A.transpose());
  } else {
    SmallQr<N, N + kMaxRows> qr;
    narrows = z_is_identity_ ? complementOfRows(qr, level.A.transpose())
                             : complementOfRows(qr, (level.A * Z_).transpose());  // dz × m
  }
  if (!narrows) return;
  Basis narrowed;
  toVariables(free, narrowed);
  Z_ = narrowed;
  z_is_identity_ = false;
}

template <int N>
void BasicSolver<N>::toVariables(const Small<N>& coordinates, Basis& directions) const {
  if (z_is_identity_) {
    directions = coordinates;
  } else {
    directions.noalias() = Z_ * coordinates;
  }
}

template class BasicSolver<kVars>;
template class BasicSolver<kVars + kMaxGeneralRows>;

}  // namespace teleloco::hqp
