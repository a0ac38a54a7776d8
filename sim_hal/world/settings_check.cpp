#include "sim_hal/world/settings_check.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace teleloco::sim {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("WorldSettings." + field + ": " + why);
}

void requirePositive(const std::string& field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    fail(field, "must be positive and finite (got " + std::to_string(value) + ")");
  }
}

void requireFinite(const std::string& field, const Pose& pose) {
  if (!pose.R.allFinite() || !pose.p.allFinite()) fail(field, "must be finite");
  if (!(pose.R.transpose() * pose.R).isIdentity(1e-9) || pose.R.determinant() < 0.0) {
    fail(field, "R must be a rotation matrix");
  }
}

void requireInLimits(const std::string& field, const Model& model, const VecN& q) {
  for (int i = 0; i < kDof; ++i) {
    if (!(std::isfinite(q(i)) && q(i) >= model.q_min(i) && q(i) <= model.q_max(i))) {
      fail(field + "[" + std::to_string(i) + "]",
           "outside the joint limits [" + std::to_string(model.q_min(i)) + ", " +
               std::to_string(model.q_max(i)) + "] (got " + std::to_string(q(i)) + ")");
    }
  }
}

}  // namespace

void validateWorldSettings(const Model& model, const WorldSettings& s) {
  requirePositive("step", s.step);
  const double per_ms = std::round(1e-3 / s.step);
  if (per_ms < 1.0 || std::abs(per_ms * s.step - 1e-3) > 1e-12) {
    fail("step", "1 ms must be a whole number of steps (got " + std::to_string(s.step) + " s)");
  }
  requirePositive("geometry.wheel_radius", s.geometry.wheel_radius);
  requirePositive("geometry.half_length", s.geometry.half_length);
  requirePositive("geometry.half_width", s.geometry.half_width);
  requirePositive("drive.time_constant", s.drive.time_constant);
  requirePositive("drive.wheel_accel_max", s.drive.wheel_accel_max);
  requirePositive("drive.wheel_speed_max", s.drive.wheel_speed_max);
  requirePositive("drive.force_max", s.drive.force_max);
  requirePositive("drive.torque_max", s.drive.torque_max);
  requirePositive("base_mass", s.base_mass);
  requirePositive("base_size.x", s.base_size.x());
  requirePositive("base_size.y", s.base_size.y());
  requirePositive("base_size.z", s.base_size.z());
  if (!s.base_start.allFinite()) fail("base_start", "must be finite");
  requireFinite("arm_mount", s.arm_mount);
  requireInLimits("follower_q0", model, s.follower_q0);
  if (s.with_leader) {
    requireFinite("leader_root", s.leader_root);
    requireInLimits("leader_q0", model, s.leader_q0);
  }
  if (!(std::isfinite(s.gravity) && s.gravity >= 0.0)) fail("gravity", "must be finite, ≥ 0");
  for (int i = 0; i < kDof; ++i) {
    if (!(model.body[static_cast<std::size_t>(i)].mass > 0.0)) {
      throw std::invalid_argument("World: model body " + std::to_string(i) +
                                  " must have a positive mass");
    }
  }
}

}  // namespace teleloco::sim
