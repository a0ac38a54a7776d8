// The robot's half of eqs. 1 and 4: the station's offset composed with the robot's own anchor,
// checked against the composition written out independently, and the wind-up bound.
#include <gtest/gtest.h>

#include <cmath>

#include "control/interfaces/operator_reference.h"
#include "tests/support/alloc_guard.h"

namespace teleloco {
namespace {

Pose pose(const Vec3& p, double angle, const Vec3& axis) {
  return {Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix(), p};
}

constexpr ReferenceBounds kWide{1.0, 3.0};

TEST(OperatorReference, TheMouseOffsetComposesInTheAnchorsTipFrame) {
  const Pose anchor = pose(Vec3(0.5, 0.1, 0.4), 0.7, Vec3(1, 2, 3));
  const Pose offset = pose(Vec3(0.01, -0.02, 0.03), 0.1, Vec3(0, 1, 0));
  OperatorReference r(kWide);
  r.anchor(anchor);
  const TipReference& ref = r.update(OffsetFrame::kAnchorTip, offset, Vec6::Zero(), anchor);
  // ^W T_ref = ^W T_anchor · ^anchor T_offset, as a 4×4 product.
  const Eigen::Matrix4d expected = anchor.matrix() * offset.matrix();
  EXPECT_TRUE(ref.pose.matrix().isApprox(expected, 1e-12));
  EXPECT_FALSE(r.bounded());
}

TEST(OperatorReference, TheArmOffsetComposesInTheRootFrame) {
  const Pose anchor = pose(Vec3(0.5, 0.1, 0.4), 0.7, Vec3(1, 2, 3));
  const Pose offset = pose(Vec3(0.01, -0.02, 0.03), 0.1, Vec3(0, 1, 0));
  OperatorReference r(kWide);
  r.anchor(anchor);
  const TipReference& ref = r.update(OffsetFrame::kRoot, offset, Vec6::Zero(), anchor);
  EXPECT_TRUE(ref.pose.p.isApprox(anchor.p + offset.p, 1e-12));
  EXPECT_TRUE(ref.pose.R.isApprox(offset.R * anchor.R, 1e-12));
}

TEST(OperatorReference, TheTwistIsRotatedIntoTheRootFrameForTheMouse) {
  const Pose anchor = pose(Vec3(0.5, 0.1, 0.4), M_PI / 2, Vec3(0, 0, 1));
  OperatorReference r(kWide);
  r.anchor(anchor);
  const Vec6 local = (Vec6() << 0.2, 0, 0, 0, 0, 0.5).finished();
  const Vec6& twist = r.update(OffsetFrame::kAnchorTip, Pose{}, local, anchor).twist;
  EXPECT_TRUE(twist.isApprox((Vec6() << 0, 0.2, 0, 0, 0, 0.5).finished(), 1e-12));  // x_tip is y_root
  EXPECT_TRUE(r.update(OffsetFrame::kRoot, Pose{}, local, anchor).twist.isApprox(local));
}

TEST(OperatorReference, ABlockedTipHoldsTheReferenceWithinTheBoundAndDropsTheExcess) {
  const ReferenceBounds bounds{0.05, 0.3};
  const Pose tip = pose(Vec3(0.5, 0.0, 0.4), 0.2, Vec3(1, 0, 0));
  for (OffsetFrame frame : {OffsetFrame::kAnchorTip, OffsetFrame::kRoot}) {
    OperatorReference r(bounds);
    r.anchor(tip);
    // The operator pushes 1 m and 1 rad; the tip does not move.
    Pose offset;
    for (int k = 1; k <= 100; ++k) {
      offset = pose(Vec3(0.01 * k, 0, 0), 0.01 * k, Vec3(0, 0, 1));
      r.update(frame, offset, Vec6::Ones(), tip);
      EXPECT_LE((r.reference().pose.p - tip.p).norm(), bounds.position + 1e-12);
      EXPECT_LE(Eigen::AngleAxisd(r.reference().pose.R * tip.R.transpose()).angle(), bounds.rotation + 1e-12);
    }
    EXPECT_TRUE(r.bounded());
    EXPECT_EQ(r.reference().twist, Vec6::Zero()) << "no feed-forward into a blocked direction";
    // The operator comes back by 5 cm: the reference moves back by 5 cm at once — the excess
    // was dropped, not stored (without the bound it would still be 95 cm away).
    const Vec3 held = r.reference().pose.p;
    Pose back = offset;
    back.p.x() -= 0.05;
    r.update(frame, back, Vec6::Zero(), tip);
    EXPECT_LT((r.reference().pose.p - held).norm(), 0.05 + 1e-9);
    EXPECT_GT((r.reference().pose.p - held).norm(), 0.03);
    EXPECT_LE((r.reference().pose.p - tip.p).norm(), bounds.position + 1e-12);
  }
}

TEST(OperatorReference, BoundsAreValidatedWithTheirUnits) {
  EXPECT_STREQ(validate(ReferenceBounds{}), "");
  EXPECT_NE(std::string(validate(ReferenceBounds{0.0, 0.3})).find(" m"), std::string::npos);
  EXPECT_NE(std::string(validate(ReferenceBounds{0.05, -1.0})).find("rad"), std::string::npos);
}

TEST(OperatorReference, AllocatesNothing) {
  OperatorReference r(ReferenceBounds{});
  r.anchor(Pose{});
  const Pose offset = pose(Vec3(0.2, 0, 0), 0.5, Vec3(0, 1, 0));
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    checksum += r.update(i % 2 ? OffsetFrame::kRoot : OffsetFrame::kAnchorTip, offset, Vec6::Ones(), Pose{}).pose.p(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
