#include "control/interfaces/mouse_mapping.h"

#include <cmath>

namespace teleloco {

const char* validate(const MouseMappingSettings& s) {
  if (!((s.base_max.array() > 0.0).all() && s.base_max.allFinite())) {
    return "base_max must be positive";
  }
  if (!(s.step_translation > 0.0 && s.step_translation < 0.1)) {
    return "step_translation must be in (0, 0.1) m";
  }
  if (!(s.step_rotation > 0.0 && s.step_rotation < 0.5)) return "step_rotation must be in (0, 0.5) rad";
  return "";
}

Vec3 baseTwistFromMouse(const Vec6& dx, const MouseMappingSettings& s) {
  return (dx.head<3>() / 100.0).cwiseProduct(s.base_max);
}

Mat3 rotationXYZ(const Vec3& a) {
  return (Eigen::AngleAxisd(a.x(), Vec3::UnitX()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(a.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

Pose endEffectorIncrement(const Vec6& dx, const MouseMappingSettings& s) {
  Pose increment;
  increment.p = dx.head<3>() / 100.0 * s.step_translation;
  increment.R = rotationXYZ(dx.tail<3>() / 100.0 * s.step_rotation);
  return increment;
}

}  // namespace teleloco
