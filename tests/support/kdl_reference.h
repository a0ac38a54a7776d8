#pragma once
/// @file kdl_reference.h
/// KDL (Orocos Kinematics and Dynamics Library, from Debian) on the same URDF: the independent
/// reference teleloco's model is checked and benchmarked against. Test-only, host-only.

#include <memory>
#include <string>

#include "control/model/types.h"

namespace teleloco::test {

struct KdlResult {
  Pose tip;
  Jacobian J;
  Vec6 Jdot_qd;
  VecN g;
  VecN c;  ///< C(q, q̇) q̇
  MatN H;
};

class KdlReference {
 public:
  KdlReference(const std::string& urdf_path, const std::string& root, const std::string& tip,
               const Vec3& gravity);
  ~KdlReference();
  KdlReference(const KdlReference&) = delete;
  KdlReference& operator=(const KdlReference&) = delete;

  /// FK of the tip, J, J̇ q̇, g, C q̇ and H at (q, q̇), each from KDL's own solver.
  void compute(const VecN& q, const VecN& qd, KdlResult& out);
  /// Pose of the frame after segment `segment` of the KDL chain (fixed segments included).
  Pose segmentPose(const VecN& q, int segment);
  int segmentCount() const;
  /// Inverse dynamics τ(q, q̇, q̈) by KDL's recursive Newton–Euler solver.
  VecN inverseDynamics(const VecN& q, const VecN& qd, const VecN& qdd);

 private:
  struct Solvers;
  std::unique_ptr<Solvers> s_;
};

}  // namespace teleloco::test
