#pragma once
/// @file small_qr.h
/// Householder QR with column pivoting (A P = Q R) for the HQP's small blocks: at most
/// MaxRows × MaxCols, sizes set at run time, no allocation. The arithmetic is that of Eigen's
/// ColPivHouseholderQR (the same reflectors; the same pivot order up to rounding in the column
/// norms); at these sizes (1–23 × 1–7) Eigen's generic code spends most of its instructions on
/// bookkeeping, which is what bench_hqp paid.
/// Q is kept as its reflectors H_k = I − τ_k v_k v_kᵀ (v_k(k) = 1, the rest of v_k below R's
/// diagonal), Q = H_0 H_1 … H_{s−1}.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace teleloco::hqp {

/// Rows and Cols fix the size at compile time (the loops' bounds are then constants, and the
/// compiler unrolls the inner ones); Eigen::Dynamic leaves it to each compute().
template <int MaxRows, int MaxCols, int Rows = Eigen::Dynamic, int Cols = Eigen::Dynamic>
class SmallQr {
 public:
  using Index = Eigen::Index;
  using Matrix = Eigen::Matrix<double, Rows, Cols, 0, MaxRows, MaxCols>;

  template <typename Derived>
  void compute(const Eigen::MatrixBase<Derived>& a) {
    qr_ = a;
    const Index size = std::min(qr_.rows(), qr_.cols());
    for (Index j = 0; j < qr_.cols(); ++j) permutation_[static_cast<std::size_t>(j)] = static_cast<int>(j);
    for (Index k = 0; k < size; ++k) {
      pivot(k);
      reflect(k);
    }
  }

  Index rows() const { return qr_.rows(); }
  Index cols() const { return qr_.cols(); }
  /// The number of leading |R_kk| above `threshold` (absolute): the numerical rank.
  Index rank(double threshold) const {
    const Index size = std::min(qr_.rows(), qr_.cols());
    Index r = 0;
    while (r < size && std::abs(qr_(r, r)) > threshold) ++r;
    return r;
  }
  /// R on and above the diagonal (the reflectors below it).
  const Matrix& matrixQR() const { return qr_; }
  /// The column of A that is column j of A P.
  int permutation(Index j) const { return permutation_[static_cast<std::size_t>(j)]; }

  /// v ← Qᵀ v with Q's first `count` reflectors: exact on v's first `count` entries, which is
  /// all a solve at rank `count` reads.
  template <typename Vec>
  void applyQTranspose(Index count, Vec& v) const {
    for (Index k = 0; k < count; ++k) reflectRows(k, v);
  }

  /// An orthonormal basis (rows × (rows − rank)) of the complement of the span of A's first
  /// `rank` pivoted columns: the last columns of H_0 … H_{rank−1}.
  template <typename Out>
  void complement(Index rank, Out& basis) const {
    const Index m = qr_.rows();
    basis.setZero(m, m - rank);
    basis.bottomRows(m - rank).setIdentity();
    for (Index k = rank - 1; k >= 0; --k) {
      for (Index j = 0; j < basis.cols(); ++j) {
        auto column = basis.col(j);
        reflectRows(k, column);
      }
    }
  }

  /// v ← R11⁻¹ v for R's leading rank × rank block (v's first `rank` entries; back
  /// substitution in plain loops, for the same reason as reflectRows).
  template <typename Vec>
  void solveR(Index rank, Vec& v) const {
    for (Index i = rank - 1; i >= 0; --i) {
      double s = v(i);
      for (Index j = i + 1; j < rank; ++j) s -= qr_(i, j) * v(j);
      v(i) = s / qr_(i, i);
    }
  }

  /// The basic solution of A x = rhs at rank `rank` (x is zero on the other pivoted columns),
  /// as Eigen's ColPivHouseholderQR::solve.
  template <typename Rhs, typename X>
  void solve(Index rank, const Rhs& rhs, X& x) const {
    typename Rhs::PlainObject c = rhs;
    applyQTranspose(rank, c);
    solveR(rank, c);
    x.setZero(qr_.cols());
    for (Index i = 0; i < rank; ++i) x(permutation(i)) = c(i);
  }

 private:
  // Brings the column with the largest norm below row k to position k. The norms are computed
  // afresh (Eigen downdates them): as cheap at these sizes, and never inaccurate.
  void pivot(Index k) {
    Index best = k;
    double best_norm = -1.0;
    for (Index j = k; j < qr_.cols(); ++j) {
      double norm = 0.0;
      for (Index i = k; i < qr_.rows(); ++i) norm += qr_(i, j) * qr_(i, j);
      if (norm > best_norm) best_norm = norm, best = j;
    }
    if (best == k) return;
    qr_.col(k).swap(qr_.col(best));
    std::swap(permutation_[static_cast<std::size_t>(k)], permutation_[static_cast<std::size_t>(best)]);
  }

  // The reflector that zeroes column k below the diagonal (Eigen's makeHouseholder), applied
  // to the columns on its right.
  void reflect(Index k) {
    const Index tail = qr_.rows() - k - 1;
    auto essential = qr_.col(k).tail(tail);
    const double c0 = qr_(k, k);
    const double tail_norm = essential.squaredNorm();
    double beta = c0;
    double tau = 0.0;
    if (tail_norm > std::numeric_limits<double>::min()) {
      beta = std::sqrt(c0 * c0 + tail_norm);
      if (c0 >= 0.0) beta = -beta;
      essential *= 1.0 / (c0 - beta);  // one division, not one per entry
      tau = (beta - c0) / beta;
    } else {
      essential.setZero();
    }
    qr_(k, k) = beta;
    tau_[static_cast<std::size_t>(k)] = tau;
    for (Index j = k + 1; j < qr_.cols(); ++j) {
      auto column = qr_.col(j);
      reflectRows(k, column);
    }
  }

  // v ← H_k v (H_k acts on v's entries k and below). Plain loops: at 1–7 entries Eigen's
  // vectorised segments cost more in set-up than in arithmetic.
  template <typename Vec>
  void reflectRows(Index k, Vec& v) const {
    const double tau = tau_[static_cast<std::size_t>(k)];
    if (tau == 0.0) return;
    const Index length = qr_.rows() - k;
    const double* essential = &qr_.coeffRef(k, k);  // essential[0] stands for v_k(k) = 1
    double* x = &v.coeffRef(k);
    double w = x[0];
    for (Index i = 1; i < length; ++i) w += essential[i] * x[i];
    w *= tau;
    x[0] -= w;
    for (Index i = 1; i < length; ++i) x[i] -= w * essential[i];
  }

  Matrix qr_;
  std::array<double, MaxRows < MaxCols ? MaxRows : MaxCols> tau_{};
  std::array<int, MaxCols> permutation_{};
};

}  // namespace teleloco::hqp
