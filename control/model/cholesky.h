#pragma once
/// @file cholesky.h
/// Cholesky factor and inverse of small fixed-size symmetric positive-definite matrices (the
/// 7×7 joint inertia, the 6×6 operational-space and manipulability matrices). Plain loops with
/// compile-time bounds: the compiler unrolls them, and for these sizes they run about twice as
/// fast as Eigen's general LLT followed by a solve against the identity.

#include <cmath>

#include <Eigen/Core>

#include "control/model/unroll.h"

namespace teleloco {

template <int n>
using Square = Eigen::Matrix<double, n, n>;

/// Lower factor L with A = L Lᵀ (only A's lower triangle is read; L's upper triangle is left
/// as it was). False, with L partly written, if A is not numerically positive definite.
template <int n>
[[nodiscard]] bool choleskyFactor(const Square<n>& A, Square<n>& L) {
  TELELOCO_UNROLL
  for (int j = 0; j < n; ++j) {
    double d = A(j, j);
    TELELOCO_UNROLL
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > 0.0)) return false;  // also catches NaN
    // 1/L(j, j) as sqrt(d) · (1/d): the square root and the division both start from d and
    // run side by side, where 1/sqrt(d) would wait for one before the other. Each column's
    // chain (and the next column needs this one's) is then a square root long, not both.
    L(j, j) = std::sqrt(d);
    const double inv = L(j, j) * (1.0 / d);
    TELELOCO_UNROLL
    for (int i = j + 1; i < n; ++i) {
      double s = A(i, j);
      TELELOCO_UNROLL
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s * inv;
    }
  }
  return true;
}

/// A⁻¹ = L⁻ᵀ L⁻¹ from the lower factor of A.
template <int n>
void choleskyInverse(const Square<n>& L, Square<n>& A_inv) {
  double M[n][n];  // L⁻¹; only its lower triangle is written and read
  // n divisions, not n(n+1)/2: every entry of row i is scaled by the reciprocal of L(i, i)
  // (a division takes several times a multiplication's time, and they dominate at these sizes).
  TELELOCO_UNROLL
  for (int i = 0; i < n; ++i) M[i][i] = 1.0 / L(i, i);
  TELELOCO_UNROLL
  for (int j = 0; j < n; ++j) {
    TELELOCO_UNROLL
    for (int i = j + 1; i < n; ++i) {
      double s = 0.0;
      TELELOCO_UNROLL
      for (int k = j; k < i; ++k) s -= L(i, k) * M[k][j];
      M[i][j] = s * M[i][i];
    }
  }
  TELELOCO_UNROLL
  for (int i = 0; i < n; ++i) {
    TELELOCO_UNROLL
    for (int j = 0; j <= i; ++j) {
      double s = 0.0;
      TELELOCO_UNROLL
      for (int k = i; k < n; ++k) s += M[k][i] * M[k][j];
      A_inv(i, j) = s;
      A_inv(j, i) = s;
    }
  }
}

/// The lower triangle of A Bᵀ (rows × rows) where that product is known to be symmetric (J Jᵀ,
/// J H⁻¹ Jᵀ): half the products of a full one, and all choleskyFactor reads.
template <int rows, int cols>
void lowerProductTranspose(const Eigen::Matrix<double, rows, cols>& A,
                           const Eigen::Matrix<double, rows, cols>& B, Square<rows>& out) {
  TELELOCO_UNROLL
  for (int j = 0; j < rows; ++j) {
    TELELOCO_UNROLL
    for (int i = j; i < rows; ++i) {
      double s = 0.0;
      TELELOCO_UNROLL
      for (int k = 0; k < cols; ++k) s += A(i, k) * B(j, k);
      out(i, j) = s;
    }
  }
}

/// sqrt(det(A)) from A's lower Cholesky factor.
template <int n>
double sqrtDeterminant(const Square<n>& L) {
  return L.diagonal().prod();
}

}  // namespace teleloco
