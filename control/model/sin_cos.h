#pragma once
/// @file sin_cos.h
/// Sine and cosine of one angle together, for the forward kinematics' joint rotations: a
/// quadrant reduction and two short polynomials, inline. About a third of the instructions of
/// libm's sincos (a call with range tests for any double), the same to an ulp or two, and the
/// same bits on every machine that rounds IEEE double the same, whatever its libm.

#include <cmath>

namespace teleloco {

struct SinCos {
  double sin;
  double cos;
};

/// sin(angle) and cos(angle), within 2 ulp of the exact values for |angle| ≤ 1e5 rad; beyond
/// that (no joint turns so far) and for NaN, libm's.
inline SinCos sinCos(double angle) {
  if (!(std::abs(angle) <= 1e5)) return {std::sin(angle), std::cos(angle)};
  // k = round(angle / (π/2)) by the 1.5·2⁵² shift (exact for |k| < 2⁵¹), and r = angle − k·π/2
  // with π/2 split in three (Cody–Waite): the first two parts have 33 significant bits, so
  // k·part is exact for |k| < 2²⁰ and r keeps its bits. |r| ≤ π/4.
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kShift = 0x1.8p52;
  constexpr double kPiOver2Hi = 0x1.921fb54400000p+0;
  constexpr double kPiOver2Mid = 0x1.0b4611a600000p-34;
  constexpr double kPiOver2Lo = 0x1.3198a2e037073p-69;
  const double k = (angle * kTwoOverPi + kShift) - kShift;
  const double r = ((angle - k * kPiOver2Hi) - k * kPiOver2Mid) - k * kPiOver2Lo;
  // Taylor series in r² to r¹⁷ and r¹⁶: the first term left out is below 1e-19 at |r| = π/4.
  const double z = r * r;
  const double sin_r =
      r + r * z * (-1.0 / 6.0 + z * (1.0 / 120.0 + z * (-1.0 / 5040.0 + z * (1.0 / 362880.0 +
      z * (-1.0 / 39916800.0 + z * (1.0 / 6227020800.0 + z * (-1.0 / 1307674368000.0 +
      z * (1.0 / 355687428096000.0))))))));
  const double cos_r =
      1.0 - 0.5 * z + z * z * (1.0 / 24.0 + z * (-1.0 / 720.0 + z * (1.0 / 40320.0 +
      z * (-1.0 / 3628800.0 + z * (1.0 / 479001600.0 + z * (-1.0 / 87178291200.0 +
      z * (1.0 / 20922789888000.0 + z * (-1.0 / 6402373705728000.0))))))));
  switch (static_cast<long>(k) & 3) {  // the quadrant: angle = r + quadrant·π/2 (mod 2π)
    case 0: return {sin_r, cos_r};
    case 1: return {cos_r, -sin_r};
    case 2: return {-sin_r, -cos_r};
    default: return {-cos_r, sin_r};
  }
}

}  // namespace teleloco
