// The torque safety stage on its own, and as the leader arm's would use it: its safe torque is
// gravity compensation g(q), computed from a state that may be garbage.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/follower/torque_safety.h"
#include "control/model/update.h"
#include "tests/support/alloc_guard.h"
#include "tests/support/panda.h"

namespace teleloco {
namespace {

const VecN kTauMax = (VecN() << 87, 87, 87, 87, 12, 12, 12).finished();
constexpr double kRate = 1000.0;  // [N·m/s]
constexpr double kDt = 1e-3;

TEST(TorqueSafety, PassesAFeasibleTorqueUnchanged) {
  TorqueSafety s(kTauMax, kRate);
  const VecN tau = (VecN() << 10, -20, 5, -8, 1, -2, 0.5).finished();
  s.reset(tau);
  const VecN wanted = tau + VecN::Constant(0.3);  // within one tick's rate
  EXPECT_EQ(s.apply(wanted, kDt), wanted);
  EXPECT_EQ(s.fault(), TorqueFault::kNone);
  EXPECT_EQ(s.nonFiniteTicks() + s.effortLimitedTicks() + s.rateLimitedTicks(), 0u);
}

TEST(TorqueSafety, ANonFiniteTorqueKeepsTheLastSafeOneAndReportsAFault) {
  TorqueSafety s(kTauMax, kRate);
  const VecN safe = (VecN() << 1, -2, 3, -4, 0.5, -0.5, 0.1).finished();
  s.reset(safe);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (int j = 0; j < kDof; ++j) {
      VecN wanted = safe;
      wanted(j) = bad;
      const VecN& out = s.apply(wanted, kDt);
      ASSERT_TRUE(out.allFinite()) << "joint " << j;
      EXPECT_EQ(out, safe) << "joint " << j;
      EXPECT_EQ(s.fault(), TorqueFault::kNonFinite);
    }
  }
  EXPECT_EQ(s.nonFiniteTicks(), 3u * kDof);
  // A bad dt is as bad as a bad torque.
  for (const double dt : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(s.apply(safe + VecN::Constant(0.5), dt), safe) << dt;
    EXPECT_EQ(s.fault(), TorqueFault::kNonFinite) << dt;
  }
  // Good input again: the fault clears, the torque moves on from the safe one.
  EXPECT_EQ(s.apply(safe + VecN::Constant(0.5), kDt), safe + VecN::Constant(0.5));
  EXPECT_EQ(s.fault(), TorqueFault::kNone);
  EXPECT_EQ(s.nonFiniteTicks(), 3u * kDof + 4u);
}

TEST(TorqueSafety, ANonFiniteResetStartsFromZeroTorque) {
  TorqueSafety s(kTauMax, kRate);
  s.reset(VecN::Constant(std::nan("")));
  EXPECT_EQ(s.torque(), VecN::Zero());
  EXPECT_EQ(s.fault(), TorqueFault::kNonFinite);
  s.reset(VecN::Constant(500.0));  // beyond the effort limits
  EXPECT_EQ(s.torque(), kTauMax);
  EXPECT_EQ(s.fault(), TorqueFault::kNone);
}

TEST(TorqueSafety, EffortAndRateLimitsHold) {
  TorqueSafety s(kTauMax, kRate);
  s.reset(VecN::Zero());
  const VecN wanted = (VecN() << 500, -500, 100, -90, 50, -13, 12).finished();
  VecN before = s.torque();
  int rate_limited = 0;
  for (int i = 0; i < 200; ++i) {
    const VecN& tau = s.apply(wanted, kDt);
    ASSERT_LE((tau - before).cwiseAbs().maxCoeff(), kRate * kDt * (1 + 1e-12)) << "tick " << i;
    ASSERT_TRUE((tau.cwiseAbs().array() <= kTauMax.array()).all()) << "tick " << i;
    rate_limited += tau != wanted.cwiseMax(-kTauMax).cwiseMin(kTauMax) ? 1 : 0;  // held back
    before = tau;
  }
  // It climbed at the rate limit and settled on the effort limits (or the wanted torque).
  const VecN settled = wanted.cwiseMax(-kTauMax).cwiseMin(kTauMax);
  EXPECT_TRUE(s.torque().isApprox(settled, 1e-12)) << s.torque().transpose();
  EXPECT_EQ(s.fault(), TorqueFault::kNone);
  EXPECT_EQ(s.effortLimitedTicks(), 200u);  // joints 0, 1, 2, 3, 5 want more than their limit
  EXPECT_EQ(s.rateLimitedTicks(), static_cast<std::uint64_t>(rate_limited));
  EXPECT_EQ(rate_limited, 86);  // 87 N·m at 1 N·m per tick, the last step not held back
  // A sudden reversal is rate limited too.
  const VecN& tau = s.apply(-wanted, kDt);
  EXPECT_TRUE((tau - settled).cwiseAbs().isApprox(VecN::Constant(kRate * kDt), 1e-9));
}

TEST(TorqueSafety, GuardsTheLeadersGravityCompensationFromABadState) {
  // The leader in manipulation mode sends g(q); a non-finite joint reading makes g non-finite.
  const Model& model = test::pandaModel();
  Data data;
  const VecN q = (VecN() << 0.1, -0.4, 0.0, -2.0, 0.0, 1.9, 0.7).finished();
  updateModel(model, data, q, VecN::Zero());
  TorqueSafety s(model.tau_max, kRate);
  s.reset(data.g);
  EXPECT_TRUE(s.apply(data.g, kDt).isApprox(data.g, 1e-15));
  const VecN safe = s.torque();
  VecN bad = q;
  bad(3) = std::nan("");
  updateModel(model, data, bad, VecN::Zero());
  ASSERT_FALSE(data.g.allFinite());
  const VecN& out = s.apply(data.g, kDt);
  EXPECT_TRUE(out.allFinite());
  EXPECT_EQ(out, safe);
  EXPECT_EQ(s.fault(), TorqueFault::kNonFinite);
}

TEST(TorqueSafety, AllocatesNothing) {
  TorqueSafety s(kTauMax, kRate);
  double checksum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 10000; ++i) {
    VecN wanted = VecN::Constant(100.0 * std::sin(1e-3 * i));
    if (i % 100 == 0) wanted(2) = std::nan("");
    checksum += s.apply(wanted, kDt)(0);
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(TorqueSafety, LimitsAreValidated) {
  EXPECT_STREQ(validateTorqueLimits(kTauMax, kRate), "");
  VecN bad = kTauMax;
  bad(4) = 0.0;
  EXPECT_STRNE(validateTorqueLimits(bad, kRate), "");
  bad(4) = std::nan("");
  EXPECT_STRNE(validateTorqueLimits(bad, kRate), "");
  EXPECT_STRNE(validateTorqueLimits(kTauMax, 0.0), "");
  EXPECT_STRNE(validateTorqueLimits(kTauMax, std::numeric_limits<double>::infinity()), "");
}

}  // namespace
}  // namespace teleloco
