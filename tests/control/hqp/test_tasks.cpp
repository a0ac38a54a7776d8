// The task rows of eqs. 7–10 and 15: each against its defining property.
#include <gtest/gtest.h>
#include <limits>

#include <Eigen/QR>

#include "control/hqp/tasks.h"
#include "control/model/indices.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/panda.h"
#include "tests/support/random_states.h"

namespace teleloco {
namespace {

Mat3 rotation(double angle, const Vec3& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(OrientationError, IsTheRotationVectorOfTheDifference) {
  test::RandomStates random(test::pandaModel(), 3);
  for (int s = 0; s < 1000; ++s) {
    const Vec3 axis = random.symmetric(1.0).head<3>().normalized();
    const double angle = random.uniform(0.0, 3.1);
    const Mat3 R_actual = rotation(random.uniform(-3, 3), random.symmetric(1.0).head<3>());
    const Mat3 R_desired = rotation(angle, axis) * R_actual;
    const Vec3 e = orientationError(R_desired, R_actual);
    EXPECT_LT((e - angle * axis).norm(), 1e-9) << angle;
  }
  EXPECT_EQ(orientationError(Mat3::Identity(), Mat3::Identity()), Vec3::Zero());
  // Half a turn: a valid axis, the full angle.
  EXPECT_NEAR(orientationError(rotation(M_PI, Vec3::UnitY()), Mat3::Identity()).norm(), M_PI,
              1e-9);
}

TEST(ClikTask, RowsAreJacobianAndFeedForwardPlusGainTimesError) {
  test::RandomStates random(test::pandaModel(), 4);
  Data data;
  updateModel(test::pandaModel(), data, random.q(), VecN::Zero());
  Pose target = data.oMtip;
  target.p += Vec3(0.01, -0.02, 0.03);
  target.R = rotation(0.1, Vec3::UnitZ()) * target.R;
  Vec6 twist;
  twist << 0.1, 0.2, 0.3, -0.1, 0.0, 0.5;
  const Vec6 gains = Vec6::Constant(10.0);
  Jacobian A;
  Vec6 b;
  clikPoseTask(data, target, twist, gains, A, b);
  EXPECT_EQ(A, data.J);
  EXPECT_TRUE(b.head<3>().isApprox(twist.head<3>() + 10.0 * Vec3(0.01, -0.02, 0.03)));
  EXPECT_TRUE(b.tail<3>().isApprox(twist.tail<3>() + 10.0 * Vec3(0, 0, 0.1)));

  Eigen::Matrix<double, 3, kDof> A3;
  Vec3 b3;
  clikPositionTask(data, target.p, twist.head<3>(), gains.head<3>(), A3, b3);
  EXPECT_EQ(A3, data.J.topRows<3>());
  EXPECT_TRUE(b3.isApprox(b.head<3>()));
  clikOrientationTask(data, target.R, twist.tail<3>(), gains.tail<3>(), A3, b3);
  EXPECT_EQ(A3, data.J.bottomRows<3>());
  EXPECT_TRUE(b3.isApprox(b.tail<3>()));
}

TEST(ClikTask, FollowingItConvergesOnAReachablePose) {
  // Integrating the least-squares answer of eq. 7 drives the pose error down exponentially.
  test::RandomStates random(test::pandaModel(), 8);
  Data data;
  for (int trial = 0; trial < 20; ++trial) {
    const VecN q_goal = 0.8 * random.q() + 0.2 * midRange(test::pandaModel());
    updateModel(test::pandaModel(), data, q_goal, VecN::Zero());
    const Pose goal = data.oMtip;
    VecN q = q_goal + random.symmetric(0.15);
    Jacobian A;
    Vec6 b;
    double first_error = 0.0;
    for (int step = 0; step < 2000; ++step) {
      updateModel(test::pandaModel(), data, q, VecN::Zero());
      clikPoseTask(data, goal, Vec6::Zero(), Vec6::Constant(5.0), A, b);
      if (step == 0) first_error = (b / 5.0).norm();
      q += 1e-3 * Eigen::Matrix<double, kDof, 6>(A.completeOrthogonalDecomposition().pseudoInverse()) * b;
    }
    updateModel(test::pandaModel(), data, q, VecN::Zero());
    clikPoseTask(data, goal, Vec6::Zero(), Vec6::Constant(5.0), A, b);
    // 2 s at gain 5: e^-10 of the start, allowing for the nonlinearity.
    EXPECT_LT((b / 5.0).norm(), 1e-3 * first_error) << "trial " << trial;
  }
}

TEST(JointRangeTask, DemandsExponentialReturnToTheTarget) {
  test::RandomStates random(test::pandaModel(), 5);
  const VecN q = random.q();
  const VecN q_bar = midRange(test::pandaModel());
  MatN A;
  VecN b;
  jointRangeTask(test::pandaModel(), q, q_bar, 2.0, A, b);
  const VecN qd = A.lu().solve(b);
  EXPECT_TRUE(qd.isApprox(-2.0 * (q - q_bar)));
  // Rows normalised by the half range (eq. 8).
  EXPECT_NEAR(A(3, 3), 1.0 / (0.5 * (test::pandaModel().q_max(3) - test::pandaModel().q_min(3))), 1e-15);
}

TEST(ManipulabilityTask, ItsDescentDirectionRaisesManipulability) {
  test::RandomStates random(test::pandaModel(), 6);
  Data data;
  const double inf = std::numeric_limits<double>::infinity();
  for (int s = 0; s < 200; ++s) {
    const VecN q = random.q();
    updateModel(test::pandaModel(), data, q, VecN::Zero());
    if (data.m < 1e-3) continue;
    Eigen::Matrix<double, 1, kDof> A;
    double b = 0.0;
    manipulabilityTask(data.m, data.grad_m, 1e-3, inf, A, b);  // eq. 15 as printed
    EXPECT_NEAR(A(0, 3), 1e-3 * data.grad_m(3), 1e-18);
    EXPECT_EQ(b, data.m);
    // The minimum-norm answer of A q̇ = b moves up the gradient.
    const VecN qd = A.transpose() * (b / A.squaredNorm());
    const double m0 = data.m;
    updateModel(test::pandaModel(), data, q + 1e-6 * qd.normalized(), VecN::Zero());
    EXPECT_GT(data.m, m0);
  }
}

TEST(ManipulabilityTask, TheAscentGainCapsTheDemandAtAGradientStep) {
  test::RandomStates random(test::pandaModel(), 7);
  Data data;
  int capped = 0;
  for (int s = 0; s < 200; ++s) {
    updateModel(test::pandaModel(), data, random.q(), VecN::Zero());
    if (data.m < 1e-3) continue;
    Eigen::Matrix<double, 1, kDof> A;
    double b = 0.0;
    const double k = 50.0, dt = 1e-3;
    manipulabilityTask(data.m, data.grad_m, dt, k, A, b);
    EXPECT_NEAR(A(0, 5), dt * data.grad_m(5), 1e-18);
    EXPECT_LE(b, data.m);
    if (b < data.m) {
      ++capped;
      // Capped, the minimum-norm answer of A q̇ = b is the gradient-ascent step itself.
      const VecN qd = A.transpose() * (b / A.squaredNorm());
      EXPECT_TRUE(qd.isApprox(k * data.grad_m, 1e-12));
    }
  }
  EXPECT_GT(capped, 100);  // ‖∇m‖² ≪ m/(kΔt) almost everywhere: the cap is what acts
  // A gain so large the cap never binds is eq. 15 as printed; at a zero gradient no demand.
  Eigen::Matrix<double, 1, kDof> A;
  double b = 0.0;
  manipulabilityTask(0.07, VecN::Constant(0.1), 1e-3, 1e12, A, b);
  EXPECT_EQ(b, 0.07);
  manipulabilityTask(0.07, VecN::Zero(), 1e-3, 50.0, A, b);
  EXPECT_EQ(b, 0.0);
  manipulabilityTask(0.07, VecN::Zero(), 1e-3, std::numeric_limits<double>::infinity(), A, b);
  EXPECT_EQ(b, 0.07);
}

TEST(RegularisationTask, ItsSquaredResidualIsTheJointVelocityIndex) {
  test::RandomStates random(test::pandaModel(), 9);
  MatN A;
  VecN b;
  regularisationTask(test::pandaModel(), A, b);
  for (int s = 0; s < 100; ++s) {
    const VecN qd = random.qd();
    EXPECT_NEAR((A * qd - b).squaredNorm(), jointVelocityIndex(test::pandaModel(), qd), 1e-12);
  }
}

}  // namespace
}  // namespace teleloco

#include "control/hqp/kinematic_box.h"
#include "tests/support/alloc_guard.h"

namespace teleloco {
namespace {

TEST(HqpBuildingBlocks, AllocateNothing) {
  const Model& model = test::pandaModel();
  auto data = std::make_unique<Data>();
  test::RandomStates random(model, 12);
  const KinematicLimits limits = kinematicLimits(model, VecN::Constant(10.0));
  const VecN q = random.q();
  const VecN qd = random.qd();
  updateModel(model, *data, q, qd);
  const Pose target = data->oMtip;
  Jacobian A_pose;
  Vec6 b_pose;
  MatN A_n;
  VecN b_n;
  Eigen::Matrix<double, 1, kDof> A_m;
  double b_m = 0.0;
  VelocityBox box;
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 100000; ++i) {
    kinematicVelocityBox(limits, q, qd, 1e-3, box);
    clikPoseTask(*data, target, Vec6::Zero(), Vec6::Constant(10.0), A_pose, b_pose);
    jointRangeTask(model, q, midRange(model), 1.0, A_n, b_n);
    manipulabilityTask(data->m, data->grad_m, 1e-3, 50.0, A_m, b_m);
    regularisationTask(model, A_n, b_n);
    checksum += box.upper(0) + b_pose(0) + b_m + A_n(0, 0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
