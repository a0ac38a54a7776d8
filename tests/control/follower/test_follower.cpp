// The follower's base kinematics and limits, and the arm's joint impedance safety stage.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <string>

#include "control/base/mecanum.h"
#include "control/follower/joint_impedance.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

TEST(Mecanum, InverseThenForwardIsTheIdentity) {
  const MecanumGeometry g;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 twist(u(rng), u(rng), u(rng));
    EXPECT_TRUE(twistFromWheelSpeeds(g, wheelSpeedsFromTwist(g, twist)).isApprox(twist, 1e-12));
  }
}

TEST(Mecanum, WheelPatternsOfTheThreeBasicMotions) {
  const MecanumGeometry g;
  const double r = g.wheel_radius;
  const double k = g.half_length + g.half_width;
  EXPECT_TRUE(wheelSpeedsFromTwist(g, Vec3(0.6, 0, 0)).isApprox(WheelSpeeds::Constant(0.6 / r)));
  EXPECT_TRUE(wheelSpeedsFromTwist(g, Vec3(0, 0.6, 0)).isApprox(WheelSpeeds(-1, 1, 1, -1) * 0.6 / r));
  EXPECT_TRUE(wheelSpeedsFromTwist(g, Vec3(0, 0, 1.0)).isApprox(WheelSpeeds(-1, 1, -1, 1) * k / r));
}

TEST(BaseTwistLimiter, RampsAtTheAccelerationLimitKeepingDirection) {
  BaseLimits limits;
  limits.a_max = Vec3(1.0, 1.0, 2.0);
  BaseTwistLimiter limiter(MecanumGeometry{}, limits);
  const Vec3 desired(0.8, 0.4, 0.0);
  Vec3 previous = Vec3::Zero();
  for (int i = 0; i < 2000; ++i) {
    const Vec3 v = limiter.update(desired, 1e-3);
    EXPECT_LE((v - previous).cwiseAbs().maxCoeff(), 1e-3 * 1.0 + 1e-12);
    if (v.norm() > 0) {
      EXPECT_NEAR(v(1) / v(0), 0.5, 1e-9);  // same direction all along
    }
    previous = v;
  }
  EXPECT_TRUE(limiter.twist().isApprox(desired));
  // A stop request (or garbage) ramps down, it does not jump.
  const Vec3 after = limiter.update(Vec3(std::nan(""), 0, 0), 1e-3);
  EXPECT_NEAR(after(0), 0.8 - 1e-3 * 1.0, 1e-12);
}

TEST(BaseTwistLimiter, WheelSaturationScalesTheWholeTwist) {
  BaseLimits limits;
  limits.v_max = Vec3(3, 3, 3);
  limits.a_max = Vec3(1e6, 1e6, 1e6);
  limits.wheel_speed_max = 10.0;
  const MecanumGeometry g;
  BaseTwistLimiter limiter(g, limits);
  const Vec3 desired(1.5, 1.0, 0.5);
  const Vec3 v = limiter.update(desired, 1e-3);
  EXPECT_NEAR(wheelSpeedsFromTwist(g, v).cwiseAbs().maxCoeff(), 10.0, 1e-9);
  EXPECT_NEAR(v.normalized().dot(desired.normalized()), 1.0, 1e-12);
}

class Impedance : public testing::Test {
 protected:
  Model model_ = loadUrdfModel(std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf");
  Data data_;
  JointImpedanceSettings settings_;
};

TEST_F(Impedance, TorqueIsTheImpedanceLawPlusCompensation) {
  const VecN q = (VecN() << 0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.5).finished();
  const VecN qd = VecN::Constant(0.05);
  updateModel(model_, data_, q, qd);
  const VecN q_d = q + VecN::Constant(0.001);
  const VecN qd_d = VecN::Constant(0.04);
  JointImpedanceController c(model_, settings_);
  const VecN expected = settings_.stiffness * 0.001 + settings_.damping * -0.01 + data_.g + data_.c;
  c.reset(expected);  // start from it, so the rate limit does not act
  const VecN& tau = c.update(data_, q, qd, q_d, qd_d, 1e-3);
  EXPECT_TRUE(tau.isApprox(expected, 1e-12));
  EXPECT_EQ(c.fault(), TorqueFault::kNone);
}

TEST_F(Impedance, EffortAndRateLimitsAndTheNanGuard) {
  const VecN q = VecN::Zero();
  updateModel(model_, data_, q, VecN::Zero());
  JointImpedanceController c(model_, settings_);
  c.reset(VecN::Zero());
  // A huge error: the command climbs at 1000 N·m/s and stops at the effort limit.
  VecN tau;
  for (int i = 0; i < 200; ++i) {
    const VecN before = c.torque();
    tau = c.update(data_, q, VecN::Zero(), VecN::Constant(1.0), VecN::Zero(), 1e-3);
    EXPECT_LE((tau - before).cwiseAbs().maxCoeff(), 1.0 + 1e-9);
  }
  EXPECT_TRUE(tau.isApprox(model_.tau_max));
  // NaN in the reference: the last safe torque is held and the fault raised.
  VecN bad = VecN::Zero();
  bad(2) = std::nan("");
  const VecN held = c.update(data_, q, VecN::Zero(), bad, VecN::Zero(), 1e-3);
  EXPECT_EQ(c.fault(), TorqueFault::kNonFinite);
  EXPECT_EQ(held, tau);
}

TEST_F(Impedance, JointReferenceIntegratesInsideTheLimits) {
  JointReference ref(model_, settings_.max_joint_lag);
  ref.reset(model_.q_max - VecN::Constant(0.001));
  const VecN qd = VecN::Constant(1.0);
  const VecN q = model_.q_max;  // the arm is there already: the lag bound does not act
  for (int i = 0; i < 10; ++i) ref.integrate(qd, q, 1e-3);
  EXPECT_EQ(ref.position(), model_.q_max);
  EXPECT_EQ(ref.laggingJoints(), 0);
  EXPECT_EQ(ref.velocity(), VecN::Zero());  // held at the limit: q_d does not move
  ref.integrate(VecN::Constant(std::nan("")), q, 1e-3);  // ignored
  EXPECT_EQ(ref.position(), model_.q_max);
  VecN bad_q = q;
  bad_q(3) = std::nan("");
  ref.integrate(-qd, bad_q, 1e-3);  // ignored too
  EXPECT_EQ(ref.position(), model_.q_max);
  ref.integrate(-qd, q, 0.0);  // and a step that is no step
  EXPECT_EQ(ref.position(), model_.q_max);
}

TEST_F(Impedance, JointReferenceTracksFreelyWithinTheLag) {
  JointReference ref(model_, settings_.max_joint_lag);
  const VecN q0 = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
  ref.reset(q0);
  const VecN qd = (VecN() << 1.0, -0.5, 0.2, 0.0, 0.3, -0.1, 2.0).finished();
  VecN q = q0;
  for (int i = 0; i < 1000; ++i) {
    q += qd * 1e-3;  // the arm follows exactly
    const VecN& q_d = ref.integrate(qd, q - 0.5 * qd * 1e-3, 1e-3);  // half a step behind
    ASSERT_TRUE(q_d.isApprox(q, 1e-12)) << i;
    ASSERT_EQ(ref.velocity(), qd);
    ASSERT_EQ(ref.laggingJoints(), 0);
  }
}

TEST_F(Impedance, JointReferenceHeldAtTheLagMovesWithTheArm) {
  JointReference ref(model_, settings_.max_joint_lag);
  const VecN q = (VecN() << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785).finished();
  ref.reset(q);
  const VecN qd = VecN::Constant(1.0);
  for (int i = 0; i < 500; ++i) ref.integrate(qd, q, 1e-3);  // blocked at q
  EXPECT_TRUE(ref.position().isApprox(q + settings_.max_joint_lag, 1e-15));
  EXPECT_EQ(ref.laggingJoints(), kDof);
  EXPECT_TRUE(ref.velocity().isZero(1e-12));  // held: no D q̇* pull either
  // Pushed back by 0.01 rad while holding (q̇* = 0): q_d is dragged along, by exactly that.
  ref.integrate(VecN::Zero(), q - VecN::Constant(0.01), 1e-3);
  EXPECT_TRUE(ref.position().isApprox(q + settings_.max_joint_lag - VecN::Constant(0.01), 1e-12));
  EXPECT_TRUE(ref.velocity().isApprox(VecN::Constant(-10.0), 1e-9));
  EXPECT_EQ(ref.laggingJoints(), kDof);
}

TEST_F(Impedance, SettingsAreValidated) {
  EXPECT_STREQ(validate(settings_), "");
  JointImpedanceSettings s = settings_;
  s.max_joint_lag(2) = 0.0;
  EXPECT_STREQ(validate(s), "max_joint_lag must be positive and finite for every joint [rad]");
  s.max_joint_lag(2) = std::nan("");
  EXPECT_STRNE(validate(s), "");
  s = settings_;
  s.max_joint_lag(6) = std::numeric_limits<double>::infinity();
  EXPECT_STRNE(validate(s), "");
  s = settings_;
  s.stiffness(0) = -1.0;
  EXPECT_NE(std::string(validate(s)).find("stiffness"), std::string::npos);
  s = settings_;
  s.damping(1) = std::nan("");
  EXPECT_NE(std::string(validate(s)).find("damping"), std::string::npos);
  s = settings_;
  s.torque_rate_max = 0.0;
  EXPECT_NE(std::string(validate(s)).find("torque_rate_max"), std::string::npos);
}

TEST_F(Impedance, TheDefaultLagKeepsTheSpringWellInsideTheEffortLimits) {
  // K · lag is the most the stiffness term can ask for: under half the Panda's effort limit.
  const VecN spring = settings_.stiffness.cwiseProduct(settings_.max_joint_lag);
  for (int j = 0; j < kDof; ++j) EXPECT_LE(spring(j), 0.45 * model_.tau_max(j)) << "joint " << j;
}

TEST_F(Impedance, ControllersAllocateNothing) {
  updateModel(model_, data_, VecN::Zero(), VecN::Zero());
  JointImpedanceController c(model_, settings_);
  JointReference ref(model_, settings_.max_joint_lag);
  BaseTwistLimiter base(MecanumGeometry{}, BaseLimits{});
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    const VecN& q_d = ref.integrate(VecN::Constant(0.1), VecN::Zero(), 1e-3);
    checksum += c.update(data_, VecN::Zero(), VecN::Zero(), q_d, VecN::Zero(), 1e-3)(0);
    checksum += base.update(Vec3(0.3, 0.1, 0.2), 1e-3)(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace teleloco
