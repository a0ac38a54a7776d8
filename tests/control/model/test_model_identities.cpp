// Physics identities and finite-difference checks of the model: each compares two independent
// routes to the same quantity, so an error in either shows.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "control/model/dynamics.h"
#include "control/model/indices.h"
#include "control/model/kinematics.h"
#include "control/model/operational_space.h"
#include "control/model/update.h"
#include "control/model/urdf_loader.h"
#include "tests/support/random_states.h"
#include "tests/support/source_dir.h"

namespace teleloco {
namespace {

constexpr int kSamples = 200;
constexpr double kStep = 1e-6;  // central finite-difference step

class ModelIdentities : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new Model(loadUrdfModel(std::string(teleloco::test::sourceDir()) +
                                     "/models/panda/panda.urdf"));
  }
  static void TearDownTestSuite() { delete model_; }

  const Model& model() const { return *model_; }
  Data& at(const VecN& q, const VecN& qd) {
    updateModel(*model_, data_, q, qd);
    return data_;
  }
  static Model* model_;
  Data data_;
  test::RandomStates random_{*model_, 7};
};
Model* ModelIdentities::model_ = nullptr;

double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-12);
}

TEST_F(ModelIdentities, InertiaMatrixIsSymmetricPositiveDefinite) {
  for (int s = 0; s < kSamples; ++s) {
    const Data& d = at(random_.q(), VecN::Zero());
    EXPECT_LT((d.H - d.H.transpose()).norm(), 1e-14 * d.H.norm());
    Eigen::SelfAdjointEigenSolver<MatN> eig(d.H);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
    EXPECT_LT(relativeError(d.H * d.Hinv, MatN::Identity()), 1e-10);
  }
}

TEST_F(ModelIdentities, InertiaColumnsAreNewtonEulerWithUnitAccelerations) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const VecN qd = random_.qd();
    Data& d = at(q, qd);
    rnea(model(), d, qd, VecN::Zero());
    const VecN bias = d.tau;  // C q̇ + g
    EXPECT_LT(relativeError(bias, d.c + d.g), 1e-12);
    for (int i = 0; i < kDof; ++i) {
      rnea(model(), d, qd, VecN::Unit(i));
      EXPECT_LT(relativeError(d.tau - bias, d.H.col(i)), 1e-11) << "column " << i;
    }
  }
}

TEST_F(ModelIdentities, GravityIsNewtonEulerAtRest) {
  for (int s = 0; s < kSamples; ++s) {
    Data& d = at(random_.q(), VecN::Zero());
    rnea(model(), d, VecN::Zero(), VecN::Zero());
    EXPECT_LT(relativeError(d.g, d.tau), 1e-12);
  }
}

TEST_F(ModelIdentities, CoriolisMatrixFactorsTheCoriolisTorqueAndMakesHdotMinus2CSkew) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const VecN qd = random_.qd();
    const MatN H_plus = at(q + kStep * qd, qd).H;
    const MatN H_minus = at(q - kStep * qd, qd).H;
    const MatN H_dot = (H_plus - H_minus) / (2 * kStep);
    Data& d = at(q, qd);
    computeCoriolisMatrix(model(), d);
    EXPECT_LT(relativeError(d.C * qd, d.c), 1e-11);
    const MatN S = H_dot - 2 * d.C;
    EXPECT_LT((S + S.transpose()).norm(), 1e-6 * H_dot.norm());
    EXPECT_NEAR(qd.dot(S * qd), 0.0, 1e-6 * H_dot.norm() * qd.squaredNorm());
  }
}

TEST_F(ModelIdentities, JacobianMatchesFiniteDifferencesOfTheTipPose) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const Data d = at(q, VecN::Zero());
    for (int k = 0; k < kDof; ++k) {
      const Pose plus = at(q + kStep * VecN::Unit(k), VecN::Zero()).oMtip;
      const Pose minus = at(q - kStep * VecN::Unit(k), VecN::Zero()).oMtip;
      const Vec3 v = (plus.p - minus.p) / (2 * kStep);
      // Angular velocity from the skew part of Ṙ Rᵀ.
      const Mat3 W = (plus.R - minus.R) / (2 * kStep) * d.oMtip.R.transpose();
      const Vec3 w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((v - d.J.col(k).head<3>()).norm(), 1e-8);
      EXPECT_LT((w - d.J.col(k).tail<3>()).norm(), 1e-8);
    }
  }
}

TEST_F(ModelIdentities, JdotQdAndPartialDerivativesMatchFiniteDifferences) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const VecN qd = random_.qd();
    const Jacobian J_plus = at(q + kStep * qd, qd).J;
    const Jacobian J_minus = at(q - kStep * qd, qd).J;
    const Data d = at(q, qd);
    const Jacobian J_dot = (J_plus - J_minus) / (2 * kStep);
    EXPECT_LT(relativeError(d.Jdot, J_dot), 1e-7);
    EXPECT_LT(relativeError(d.Jdot_qd, J_dot * qd), 1e-7);
    for (int k = 0; k < kDof; ++k) {
      const Jacobian plus = at(q + kStep * VecN::Unit(k), qd).J;
      const Jacobian minus = at(q - kStep * VecN::Unit(k), qd).J;
      const Jacobian dJ = (plus - minus) / (2 * kStep);
      at(q, qd);
      // Joint 7's derivative is nearly zero (the tip lies on its axis): compare on J's scale.
      EXPECT_LT((jacobianPartialDerivative(data_, k) - dJ).norm(), 1e-7 * std::max(dJ.norm(), 1.0))
          << "joint " << k;
    }
  }
}

TEST_F(ModelIdentities, ManipulabilityGradientMatchesFiniteDifferences) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const Data d = at(q, VecN::Zero());
    EXPECT_NEAR(d.m, std::sqrt((d.J * d.J.transpose()).determinant()), 1e-12);
    // m goes through a Cholesky factor: a slightly larger step keeps rounding below truncation
    // (the error was checked to fall as h² from 1e-3 to 1e-5).
    constexpr double h = 1e-5;
    VecN fd;
    for (int k = 0; k < kDof; ++k) {
      fd(k) = (at(q + h * VecN::Unit(k), VecN::Zero()).m -
               at(q - h * VecN::Unit(k), VecN::Zero()).m) / (2 * h);
    }
    EXPECT_LT((d.grad_m - fd).norm(), 1e-6 * std::max(fd.norm(), 1e-3)) << q.transpose();
  }
}

TEST_F(ModelIdentities, DynamicManipulabilityIsEquation16) {
  for (int s = 0; s < kSamples; ++s) {
    const Data d = at(random_.q(), VecN::Zero());
    const MatN HHt_inv = (d.H * d.H.transpose()).inverse();
    const double expected = std::sqrt((d.J * HHt_inv * d.J.transpose()).determinant());
    EXPECT_NEAR(d.m_dyn, expected, 1e-9 * expected);
  }
}

TEST_F(ModelIdentities, DynamicManipulabilityGradientMatchesFiniteDifferences) {
  constexpr double h = 1e-5;
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const VecN analytic = dynamicManipulabilityGradient(model(), at(q, VecN::Zero()));
    VecN fd;
    for (int k = 0; k < kDof; ++k) {
      fd(k) = (at(q + h * VecN::Unit(k), VecN::Zero()).m_dyn -
               at(q - h * VecN::Unit(k), VecN::Zero()).m_dyn) / (2 * h);
    }
    // m_d spans orders of magnitude (1e-1 to 1e3 here), so rounding in the differences is
    // larger than for m; the error was checked to fall as h² down to h = 1e-4.
    EXPECT_LT((analytic - fd).norm(), 1e-5 * std::max(fd.norm(), 1e-6)) << q.transpose();
  }
}

TEST_F(ModelIdentities, OperationalSpaceIsDynamicallyConsistent) {
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const Data& d0 = at(q, VecN::Zero());
    if (d0.m < 0.03) continue;  // damping only acts below the threshold
    const Data d = d0;
    EXPECT_EQ(d.lambda_damping, 0.0);
    EXPECT_LT(relativeError(d.Lambda * (d.J * d.Hinv * d.J.transpose()), Mat6::Identity()),
              1e-9);
    EXPECT_LT(relativeError(d.J * d.Jbar, Mat6::Identity()), 1e-9);
    // Nullspace torques cause no tip acceleration, and N is a projector.
    EXPECT_LT((d.J * d.Hinv * d.N).norm(), 1e-9 * (d.J * d.Hinv).norm());
    EXPECT_LT(relativeError(d.N * d.N, d.N), 1e-9);
  }
}

TEST_F(ModelIdentities, OperationalCoriolisMatchesTheJointSpaceTerm) {
  // For q̇ = J̄ ẋ (no nullspace motion), C_X ẋ = Λ (J H⁻¹ C q̇ − J̇ q̇).
  for (int s = 0; s < kSamples; ++s) {
    const VecN q = random_.q();
    const Vec6 xd = random_.symmetric(0.5).head<6>();
    const MatN6 Jbar = at(q, VecN::Zero()).Jbar;
    if (data_.m < 0.03) continue;
    const VecN qd = Jbar * xd;
    Data& d = at(q, qd);
    computeCoriolisMatrix(model(), d);
    computeOperationalCoriolis(d);
    const Vec6 expected = d.Lambda * (d.J * d.Hinv * d.C * qd - d.Jdot_qd);
    EXPECT_LT(relativeError(d.C_X * xd, expected), 1e-8);
  }
}

TEST_F(ModelIdentities, SingularConfigurationStaysBounded) {
  // At q = 0 joints 1, 3, 5 and 7 line up: J loses rank.
  const Data& d = at(VecN::Zero(), VecN::Zero());
  EXPECT_LT(d.m, 1e-12);
  EXPECT_TRUE(d.grad_m.allFinite());
  EXPECT_GT(d.lambda_damping, 0.0);
  EXPECT_TRUE(d.Lambda.allFinite());
  EXPECT_TRUE(d.N.allFinite());
  EXPECT_LT(d.Lambda.norm(), 1e4);
  // Tip at the known home of the flange: 0.088 m forward, 0.926 m up, pointing down.
  EXPECT_TRUE(d.oMtip.p.isApprox(Vec3(0.088, 0.0, 0.926), 1e-12));
  EXPECT_TRUE(d.oMtip.R.isApprox(Vec3(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-12));
}

TEST_F(ModelIdentities, JointVelocityAndRangeIndices) {
  VecN qd = VecN::Zero();
  qd(0) = 2.175;
  qd(6) = -1.305;
  // 2.175²/2.175 + 1.305²/2.61
  EXPECT_NEAR(jointVelocityIndex(model(), qd), 2.175 + 0.6525, 1e-12);
  const VecN mid = midRange(model());
  EXPECT_NEAR(mid(3), (-3.0718 - 0.0698) / 2, 1e-12);
  EXPECT_EQ(jointRangeAvailability(model(), mid, mid), 0.0);
  VecN q = mid;
  q(3) = model().q_max(3);  // at the limit: deviation 1
  q(5) = mid(5) - 0.25 * (model().q_max(5) - model().q_min(5));  // a quarter range below: −0.5
  const VecN dev = jointRangeDeviation(model(), q, mid);
  EXPECT_NEAR(dev(3), 1.0, 1e-12);
  EXPECT_NEAR(dev(5), -0.5, 1e-12);
  EXPECT_NEAR(jointRangeAvailability(model(), q, mid), 1.25, 1e-12);
}

TEST_F(ModelIdentities, GravityFollowsTheConfiguredDirection) {
  const std::string path = std::string(teleloco::test::sourceDir()) + "/models/panda/panda.urdf";
  const Model sideways = loadUrdfModel(path, {"", "", Vec3(9.81, 0, 0)});
  Data d;
  const VecN q = random_.q();
  forwardKinematics(sideways, d, q);
  computeGravity(sideways, d);
  rnea(sideways, d, VecN::Zero(), VecN::Zero());
  EXPECT_LT(relativeError(d.g, d.tau), 1e-12);
  // Gravity along x loads joint 1 (a vertical axis) unless the arm's mass centre is on it.
  EXPECT_GT(std::abs(d.g(0)), 1e-3);
}

}  // namespace
}  // namespace teleloco
