#pragma once
/// @file least_squares.h
/// Minimum-norm least squares from a rank-revealing QR, without allocating: for the small
/// fixed-capacity matrices of the HQP, Eigen's CompleteOrthogonalDecomposition allocates a
/// temporary in the rank-deficient case, so the complete orthogonal step is done here on the
/// (at most 7-column) triangular factor.

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace teleloco::hqp {

/// y minimising ‖M y − rhs‖ and, among those, ‖y‖; `qr` holds M's factorisation (its threshold
/// decides the rank). Y must have room for M.cols() entries.
template <typename Mat, typename Rhs, typename Y>
void minimumNormSolve(const Eigen::ColPivHouseholderQR<Mat>& qr, const Rhs& rhs, Y& y) {
  constexpr int kMaxCols = Mat::MaxColsAtCompileTime;
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxCols, 1>;
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxCols, kMaxCols>;
  const Eigen::Index d = qr.cols();
  const Eigen::Index rank = qr.rank();
  y.setZero(d);
  if (rank == 0) return;

  typename Rhs::PlainObject c = rhs;
  c.applyOnTheLeft(qr.householderQ().setLength(qr.nonzeroPivots()).adjoint());
  const auto R11 = qr.matrixQR().topLeftCorner(rank, rank).template triangularView<Eigen::Upper>();
  Column basic = c.head(rank);
  R11.solveInPlace(basic);

  Column permuted(d);
  if (rank == d) {
    permuted = basic;
  } else {
    // Solutions are [basic − T w; w] with T = R11⁻¹ R12; the shortest has (TᵀT + I) w = Tᵀ basic.
    Square T = qr.matrixQR().topRightCorner(rank, d - rank);
    R11.solveInPlace(T);
    Square normal = T.transpose() * T;
    normal.diagonal().array() += 1.0;
    const Column w = normal.llt().solve(T.transpose() * basic);
    permuted.head(rank) = basic - T * w;
    permuted.tail(d - rank) = w;
  }
  y = qr.colsPermutation() * permuted;
}

}  // namespace teleloco::hqp
