// The 3D mouse chain of Sec. II-A-1, step by step, on crafted sequences.
#include <gtest/gtest.h>

#include "control/interfaces/debounced_button.h"
#include "control/interfaces/motion_axis_processor.h"
#include "control/interfaces/mouse_mapping.h"

namespace teleloco {
namespace {

Vec6 counts(double x, double y, double z, double rx, double ry, double rz) {
  return (Vec6() << x, y, z, rx, ry, rz).finished();
}

TEST(MotionAxisProcessor, NormalisesToSignedPercentWithAContinuousDeadBand) {
  MotionAxisSettings s;
  s.dead_band = Vec6::Constant(10.0);
  const MotionAxisProcessor p(s);
  EXPECT_EQ(p.normalise(Vec6::Zero()), Vec6::Zero());
  const Vec6 full = p.normalise(counts(350, -350, 0, 0, 0, 0));
  EXPECT_DOUBLE_EQ(full(0), 100.0);
  EXPECT_DOUBLE_EQ(full(1), -100.0);
  EXPECT_TRUE(p.normalise(counts(34, -34, 0, 0, 0, 0)).isZero());  // inside the 10 % band
  // Just past the band the output starts from zero: no jump.
  EXPECT_NEAR(p.normalise(counts(35.35, 0, 0, 0, 0, 0))(0), 0.1111, 1e-3);
  EXPECT_NEAR(p.normalise(counts(192.5, 0, 0, 0, 0, 0))(0), 50.0, 1e-9);  // 55 % → 50 %
  EXPECT_DOUBLE_EQ(p.normalise(counts(500, 0, 0, 0, 0, 0))(0), 100.0);    // clamped
  EXPECT_DOUBLE_EQ(p.normalise(counts(std::nan(""), 0, 0, 0, 0, 0))(0), 0.0);
}

TEST(MotionAxisProcessor, LocomotionReordersToPlanarAxes) {
  MotionAxisSettings s;
  s.window = 1;
  s.dead_band.setZero();
  MotionAxisProcessor p(s);
  p.update(counts(70, 35, 0, 0, 0, -175), ControlMode::kLocomotion, MotionMode::kTranslation);
  EXPECT_TRUE(p.average().isApprox(counts(20, 10, -50, 0, 0, 0)));
  // z, rx and ry do nothing in locomotion.
  p.update(counts(0, 0, 350, 350, 350, 0), ControlMode::kLocomotion, MotionMode::kRotation);
  EXPECT_EQ(p.average(), Vec6::Zero());
}

TEST(MotionAxisProcessor, MotionModeMasksTranslationOrRotation) {
  MotionAxisSettings s;
  s.window = 1;
  s.dead_band.setZero();
  MotionAxisProcessor p(s);
  const Vec6 raw = counts(35, 70, 105, 140, 175, 210);
  p.update(raw, ControlMode::kManipulation, MotionMode::kTranslation);
  EXPECT_TRUE(p.average().isApprox(counts(10, 20, 30, 0, 0, 0)));
  p.update(raw, ControlMode::kManipulation, MotionMode::kRotation);
  EXPECT_TRUE(p.average().isApprox(counts(0, 0, 0, 40, 50, 60)));
}

TEST(MotionAxisProcessor, MovingAverageRampsAStepOverTheWindow) {
  MotionAxisSettings s;
  s.window = 4;
  s.dead_band.setZero();
  MotionAxisProcessor p(s);
  const double expected[] = {25, 50, 75, 100, 100, 100};
  for (double e : expected) {
    const Vec6& out = p.update(counts(350, 0, 0, 0, 0, 0), ControlMode::kManipulation,
                               MotionMode::kTranslation);
    EXPECT_NEAR(out(0), e, 1e-12);
  }
  // Release: it ramps back down over the same window.
  const double down[] = {75, 50, 25, 0};
  for (double e : down) {
    EXPECT_NEAR(p.update(Vec6::Zero(), ControlMode::kManipulation, MotionMode::kTranslation)(0), e,
                1e-12);
  }
}

TEST(MotionAxisProcessor, OnlyTheDominantAxisSurvivesWithItsSign) {
  MotionAxisSettings s;
  s.window = 2;
  s.dead_band.setZero();
  MotionAxisProcessor p(s);
  // Coupled axes: y is pushed harder than x, negatively.
  p.update(counts(100, -150, 50, 0, 0, 0), ControlMode::kManipulation, MotionMode::kTranslation);
  const Vec6& out =
      p.update(counts(120, -140, 60, 0, 0, 0), ControlMode::kManipulation, MotionMode::kTranslation);
  EXPECT_EQ(out(0), 0.0);
  EXPECT_NEAR(out(1), -100.0 * 145 / 350, 1e-12);
  EXPECT_EQ(out(2), 0.0);
  // The average decides, not the last sample: x now wins on average.
  const Vec6& later =
      p.update(counts(300, -20, 0, 0, 0, 0), ControlMode::kManipulation, MotionMode::kTranslation);
  EXPECT_NEAR(later(0), 100.0 * 210 / 350, 1e-12);
  EXPECT_EQ(later(1), 0.0);
}

TEST(MotionAxisProcessor, ChangingControlModeEmptiesTheWindow) {
  MotionAxisSettings s;
  s.window = 4;
  s.dead_band.setZero();
  MotionAxisProcessor p(s);
  for (int i = 0; i < 4; ++i) p.update(counts(350, 0, 0, 0, 0, 0), ControlMode::kLocomotion, MotionMode::kTranslation);
  const Vec6& out = p.update(counts(0, 0, 350, 0, 0, 0), ControlMode::kManipulation, MotionMode::kTranslation);
  EXPECT_EQ(out(0), 0.0);  // nothing of the locomotion samples is left
  EXPECT_NEAR(out(2), 25.0, 1e-12);
}

TEST(MouseMapping, VelocityPlannerScalesToTheMaxima) {
  MouseMappingSettings s;
  const Vec3 v = baseTwistFromMouse(counts(100, -50, 25, 0, 0, 0), s);
  EXPECT_TRUE(v.isApprox(Vec3(s.base_max(0), -0.5 * s.base_max(1), 0.25 * s.base_max(2))));
}

TEST(MouseMapping, IncrementIsEquationOneInTheEndEffectorFrame) {
  MouseMappingSettings s;
  // R_x R_y R_z, in that order.
  const Vec3 a(0.1, -0.2, 0.3);
  const Mat3 Rx = Eigen::AngleAxisd(a.x(), Vec3::UnitX()).toRotationMatrix();
  const Mat3 Ry = Eigen::AngleAxisd(a.y(), Vec3::UnitY()).toRotationMatrix();
  const Mat3 Rz = Eigen::AngleAxisd(a.z(), Vec3::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(rotationXYZ(a).isApprox(Rx * Ry * Rz));

  const Pose step = endEffectorIncrement(counts(100, 0, 0, 0, 0, 50), s);
  EXPECT_TRUE(step.p.isApprox(Vec3(s.step_translation, 0, 0)));
  EXPECT_TRUE(step.R.isApprox(Eigen::AngleAxisd(0.5 * s.step_rotation, Vec3::UnitZ()).toRotationMatrix()));
  // ^W T_k = ^W T_{k-1} · ^{EE_{k-1}} T_{EE_k}: an end effector turned 90° about z moves its own
  // x along the world's y.
  Pose previous;
  previous.R = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
  previous.p = Vec3(0.5, 0.0, 0.4);
  const Pose next = previous * step;
  EXPECT_TRUE(next.p.isApprox(Vec3(0.5, s.step_translation, 0.4)));
}

TEST(DebouncedButton, OnePressPerDebouncedEdge) {
  DebouncedButton b(0.02);
  int presses = 0;
  double t = 0.0;
  auto feed = [&](bool level, double seconds) {
    for (double end = t + seconds; t < end - 1e-9; t += 0.001) presses += b.update(level, t) ? 1 : 0;
  };
  feed(false, 0.05);
  // Bounce: 3 ms on, 2 ms off, 4 ms on, then held.
  feed(true, 0.003);
  feed(false, 0.002);
  feed(true, 0.1);
  EXPECT_EQ(presses, 1);
  feed(false, 0.05);
  feed(true, 0.01);  // a 10 ms glitch is not a press
  feed(false, 0.05);
  EXPECT_EQ(presses, 1);
  feed(true, 0.05);
  EXPECT_EQ(presses, 2);
}

}  // namespace
}  // namespace teleloco
