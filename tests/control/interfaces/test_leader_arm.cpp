// The reconfigurable arm interface: eqs. 2–3 against their formula and in closed loop on the
// leader's rigid-body dynamics, the zero-torque mode, the handle-to-base planner and eq. 4.
#include <gtest/gtest.h>

#include <cstdio>

#include "control/interfaces/leader_arm.h"
#include "control/model/dynamics.h"
#include "control/model/operational_space.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

const VecN kErgonomic = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();

class LeaderArm : public testing::Test {
 protected:
  Model model_ = loadUrdfModel(std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf");
  Data data_;

  void update(const VecN& q, const VecN& qd) {
    updateModel(model_, data_, q, qd);
    computeCoriolisMatrix(model_, data_);
    computeOperationalCoriolis(data_);
  }
  PivotReference pivotAt(const VecN& q) {
    update(q, VecN::Zero());
    PivotReference pivot;
    pivot.pose = data_.oMtip;
    return pivot;
  }
  LeaderImpedanceSettings settings() const {
    LeaderImpedanceSettings s;
    s.nullspace_posture = kErgonomic;
    s.ramp_time = 0.0;
    return s;
  }
};

TEST_F(LeaderArm, AtThePivotAndPostureOnlyGravityIsCompensated) {
  const PivotReference pivot = pivotAt(kErgonomic);
  LeaderArmController c(settings());
  EXPECT_TRUE(c.update(data_, ControlMode::kLocomotion, pivot, 1e-3).isApprox(data_.g, 1e-12));
}

TEST_F(LeaderArm, DisplacedItIsEquationTwo) {
  const PivotReference pivot = pivotAt(kErgonomic);
  VecN q = kErgonomic;
  q(1) += 0.05;
  q(6) -= 0.1;
  const VecN qd = VecN::Constant(0.02);
  update(q, qd);
  const LeaderImpedanceSettings s = settings();
  LeaderArmController c(s);
  const VecN& tau = c.update(data_, ControlMode::kLocomotion, pivot, 1e-3);
  // Independently: Δx from the poses, Δẋ = J q̇, τ_n and N from their definitions.
  Vec6 dx;
  dx.head<3>() = data_.oMtip.p - pivot.pose.p;
  const Eigen::AngleAxisd turn(data_.oMtip.R * pivot.pose.R.transpose());
  dx.tail<3>() = turn.angle() * turn.axis();
  const Vec6 wrench = -(s.stiffness.cwiseProduct(dx) + s.damping.cwiseProduct(data_.J * qd));
  const VecN tau_n = -(s.nullspace_stiffness.cwiseProduct(q - kErgonomic) +
                       s.nullspace_damping.cwiseProduct(qd));
  const MatN N = MatN::Identity() -
                 data_.J.transpose() * (data_.J * data_.H.inverse() * data_.J.transpose()).inverse() *
                     data_.J * data_.H.inverse();
  EXPECT_TRUE(tau.isApprox(data_.g + data_.J.transpose() * wrench + N * tau_n, 1e-9));
}

TEST_F(LeaderArm, ReleasedHandleSettlesBackOnThePivot) {
  // Forward dynamics of the leader (q̈ = H⁻¹ (τ − C q̇ − g)): displaced by 5 cm and let go.
  const PivotReference pivot = pivotAt(kErgonomic);
  LeaderArmController c(settings());
  VecN q = kErgonomic;
  q(0) += 0.15;
  q(3) += 0.1;
  VecN qd = VecN::Zero();
  for (int i = 0; i < 4000; ++i) {
    update(q, qd);
    const VecN& tau = c.update(data_, ControlMode::kLocomotion, pivot, 1e-3);
    const VecN qdd = data_.Hinv * (tau - data_.c - data_.g);
    qd += qdd * 1e-3;  // semi-implicit Euler
    q += qd * 1e-3;
  }
  update(q, qd);
  EXPECT_LT((data_.oMtip.p - pivot.pose.p).norm(), 1e-3);
  EXPECT_LT(qd.norm(), 1e-2);
}

TEST_F(LeaderArm, TheTorqueBlendsBetweenTheLawsWithoutAStep) {
  const PivotReference pivot = pivotAt(kErgonomic);
  VecN q = kErgonomic;
  q(0) += 0.2;  // the handle well away from the pivot: a strong spring torque
  update(q, VecN::Constant(0.05));
  LeaderImpedanceSettings s = settings();
  s.ramp_time = 0.5;
  LeaderArmController c(s);
  VecN previous = c.update(data_, ControlMode::kManipulation, pivot, 1e-3);
  EXPECT_TRUE(previous.isApprox(data_.g + data_.c));
  const VecN free_torque = previous;
  double largest_step = 0.0;
  double spring = 0.0;  // largest difference between the two laws seen
  for (const ControlMode mode : {ControlMode::kLocomotion, ControlMode::kManipulation}) {
    for (int i = 0; i < 600; ++i) {
      const VecN tau = c.update(data_, mode, pivot, 1e-3);
      largest_step = std::max(largest_step, (tau - previous).cwiseAbs().maxCoeff());
      spring = std::max(spring, (tau - free_torque).cwiseAbs().maxCoeff());
      previous = tau;
    }
    EXPECT_DOUBLE_EQ(c.blend(), mode == ControlMode::kLocomotion ? 1.0 : 0.0);
  }
  // The laws differ by many N·m here, yet no tick changes the torque by more than 0.2 N·m.
  EXPECT_GT(spring, 5.0);
  EXPECT_LT(largest_step, 0.2);
  std::printf("laws differ by up to %.2f N·m; largest step per tick %.4f N·m\n", spring,
              largest_step);
}

TEST_F(LeaderArm, ManipulationIsZeroTorqueWithCompensation) {
  update(kErgonomic, VecN::Constant(0.3));
  LeaderArmController c(settings());
  EXPECT_TRUE(c.update(data_, ControlMode::kManipulation, PivotReference{}, 1e-3)
                  .isApprox(data_.g + data_.c));
}

TEST(HandleVelocityPlanner, DeadZoneLinearAndSaturated) {
  HandleVelocityPlanner p;
  EXPECT_EQ(p.twist(Vec3(0.005, -0.009, 0.0)), Vec3::Zero());
  const Vec3 half = p.twist(Vec3(0.045, -0.045, 0.045));
  EXPECT_TRUE(half.isApprox(Vec3(0.25, -0.25, 0.3)));
  EXPECT_TRUE(p.twist(Vec3(0.5, -0.5, 0.5)).isApprox(Vec3(0.5, -0.5, 0.6)));
}

// The station's half of eq. 4; the follower's pose composes with it on the robot as
// p = p_anchor + Δp, R = ΔR R_anchor.
TEST(HandleToFollower, AnchorsWithoutAJumpThenFollowsScaledAndAligned) {
  const Mat3 A = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  HandleToFollower map(A, 0.5);
  Pose follower;
  follower.p = Vec3(0.4, 0.1, 0.3);
  follower.R = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  auto compose = [&](const Pose& offset) { return Pose{offset.R * follower.R, follower.p + offset.p}; };
  Pose handle;
  handle.p = Vec3(0.3, -0.2, 0.5);
  handle.R = Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix();
  map.anchor(handle);
  EXPECT_TRUE(compose(map.update(handle)).p.isApprox(follower.p));
  EXPECT_TRUE(compose(map.offset()).R.isApprox(follower.R));
  // 2 cm along the leader's x: 1 cm along the follower's y (aligned by A, scaled by 0.5).
  handle.p.x() += 0.02;
  EXPECT_TRUE(compose(map.update(handle)).p.isApprox(follower.p + Vec3(0, 0.01, 0)));
  // A handle rotation about its own axis shows as the same relative rotation on the follower.
  const Mat3 before = compose(map.offset()).R;
  const Mat3 turn = Eigen::AngleAxisd(0.2, Vec3::UnitZ()).toRotationMatrix();
  handle.R = turn * handle.R;
  EXPECT_TRUE(compose(map.update(handle)).R.isApprox((A * turn * A.transpose()) * before));
  // The twist maps like the displacement: scaled and aligned, rotation aligned.
  const Vec6 handle_twist = (Vec6() << 0.1, 0, 0, 0, 0, 0.4).finished();
  const Vec6 expected = (Vec6() << 0, 0.05, 0, 0, 0, 0.4).finished();
  EXPECT_TRUE(map.twist(handle_twist).isApprox(expected));
}

TEST_F(LeaderArm, AllocatesNothing) {
  const PivotReference pivot = pivotAt(kErgonomic);
  LeaderArmController c(settings());
  HandleVelocityPlanner planner;
  HandleToFollower map(Mat3::Identity(), 1.0);
  map.anchor(pivot.pose);
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    const ControlMode mode = i % 500 < 250 ? ControlMode::kLocomotion : ControlMode::kManipulation;
    checksum += c.update(data_, mode, pivot, 1e-3)(0);
    checksum += planner.twist(Vec3(0.02, 0, 0))(0) + map.update(pivot.pose).p(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
