#pragma once
/// @file least_squares.h
/// Minimum-norm least squares from a rank-revealing QR, without allocating: for the small
/// fixed-capacity matrices of the HQP, Eigen's CompleteOrthogonalDecomposition allocates a
/// temporary in the rank-deficient case, so the complete orthogonal step is done here on the
/// (at most 7-column) triangular factor.

#include <Eigen/Cholesky>

#include "control/hqp/small_qr.h"

namespace teleloco::hqp {

/// y minimising ‖M y − rhs‖ and, among those, ‖y‖; `qr` holds M's factorisation, of numerical
/// rank `rank`. Y must have room for M.cols() entries.
template <int MaxRows, int MaxCols, typename Rhs, typename Y>
void minimumNormSolve(const SmallQr<MaxRows, MaxCols>& qr, Eigen::Index rank, const Rhs& rhs,
                      Y& y) {
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxCols, 1>;
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxCols, MaxCols>;
  const Eigen::Index d = qr.cols();
  y.setZero(d);
  if (rank == 0) return;

  typename Rhs::PlainObject c = rhs;
  qr.applyQTranspose(rank, c);
  Column basic = c.head(rank);
  qr.solveR(rank, basic);

  Column permuted(d);
  if (rank == d) {
    permuted = basic;
  } else {
    // Solutions are [basic − T w; w] with T = R11⁻¹ R12; the shortest has (TᵀT + I) w = Tᵀ basic.
    Square T = qr.matrixQR().topRightCorner(rank, d - rank);
    for (Eigen::Index j = 0; j < T.cols(); ++j) {
      auto column = T.col(j);
      qr.solveR(rank, column);
    }
    Square normal = T.transpose() * T;
    normal.diagonal().array() += 1.0;
    const Column w = normal.llt().solve(T.transpose() * basic);
    permuted.head(rank) = basic - T * w;
    permuted.tail(d - rank) = w;
  }
  for (Eigen::Index j = 0; j < d; ++j) y(qr.permutation(j)) = permuted(j);
}

}  // namespace teleloco::hqp
