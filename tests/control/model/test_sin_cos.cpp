// sinCos (the forward kinematics' joint rotations) against libm's sin and cos.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "control/model/sin_cos.h"

namespace teleloco {
namespace {

// |a − b| in units in the last place of b.
double ulps(double a, double b) {
  const double ulp = std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) - std::abs(b);
  return std::abs(a - b) / ulp;
}

TEST(SinCos, WithinTwoUlpOfLibmOverEveryRangeItComputes) {
  std::mt19937_64 rng(7);
  const double ranges[] = {1e-6, 0.8, 3.2, 10.0, 1e3, 1e5};  // joint angles are within ±3.2
  for (const double range : ranges) {
    std::uniform_real_distribution<double> angle(-range, range);
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double x = angle(rng);
      const SinCos sc = sinCos(x);
      worst = std::max({worst, ulps(sc.sin, std::sin(x)), ulps(sc.cos, std::cos(x))});
    }
    EXPECT_LE(worst, 2.0) << "angles within ±" << range;
  }
}

TEST(SinCos, ExactAtZeroAndRightAtTheQuadrantBoundaries) {
  EXPECT_EQ(sinCos(0.0).sin, 0.0);
  EXPECT_EQ(sinCos(0.0).cos, 1.0);
  for (int k = -64; k <= 64; ++k) {
    // Around each multiple of π/4 the quadrant switches or the two series meet.
    for (const double x : {k * M_PI / 4, std::nextafter(k * M_PI / 4, 1e9), std::nextafter(k * M_PI / 4, -1e9)}) {
      const SinCos sc = sinCos(x);
      EXPECT_NEAR(sc.sin, std::sin(x), 4e-16) << x;
      EXPECT_NEAR(sc.cos, std::cos(x), 4e-16) << x;
    }
  }
}

TEST(SinCos, BeyondItsRangeAndForNanItIsLibms) {
  for (const double x : {1e5 + 1.0, -2e6, 1e300}) {
    EXPECT_EQ(sinCos(x).sin, std::sin(x)) << x;
    EXPECT_EQ(sinCos(x).cos, std::cos(x)) << x;
  }
  for (const double x : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_TRUE(std::isnan(sinCos(x).sin)) << x;
    EXPECT_TRUE(std::isnan(sinCos(x).cos)) << x;
  }
}

}  // namespace
}  // namespace teleloco
