#pragma once
/// @file model_builder.h
/// Turns a format-neutral chain description (what a URDF says about the path from a root link to
/// a tip link) into a validated Model. Runs at start-up only: it allocates and may throw.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/model/model.h"

namespace teleloco {

/// Start-up failure of model loading or validation; what() names the source and the problem.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JointLimits {
  double lower = 0.0;     ///< [rad]
  double upper = 0.0;     ///< [rad]
  double velocity = 0.0;  ///< [rad/s]
  double effort = 0.0;    ///< [N·m]
};

/// One joint of the chain and the link it moves (its child).
struct SegmentDescription {
  enum class Type { kRevolute, kFixed, kOther };
  std::string joint_name;
  Type type = Type::kFixed;
  std::string type_name;        ///< as written in the source (for messages)
  Pose origin;                  ///< joint frame in the parent link's frame
  Vec3 axis = Vec3::UnitZ();    ///< in the joint frame; need not be normalised
  std::optional<JointLimits> limits;
  double damping = 0.0;
  std::string link_name;        ///< the child link
  /// The child link's inertial; its com/inertia are in the link frame (origin rotation applied).
  std::optional<BodyInertia> inertia;
};

struct ChainDescription {
  std::string source;  ///< file name or other origin, used in every message
  std::string root_link;
  std::string tip_link;
  std::vector<SegmentDescription> segments;  ///< root to tip
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
};

/// Validates the chain (exactly kDof revolute joints, all others fixed; limits present and sane;
/// every moved body with positive mass and a physically valid inertia) and folds fixed joints
/// into the neighbouring placements and bodies. Throws ModelError.
Model buildModel(const ChainDescription& chain);

}  // namespace teleloco
