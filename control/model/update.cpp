#include "control/model/update.h"

#include "control/model/dynamics.h"
#include "control/model/indices.h"
#include "control/model/kinematics.h"

namespace teleloco {

void updateModel(const Model& model, Data& data, const VecN& q, const VecN& qd,
                 const ModelParts& parts, const OperationalSpaceSettings& settings) {
  forwardKinematics(model, data, q);
  computeJacobian(data);
  computeVelocities(data, qd);
  computeGravity(model, data);
  computeCoriolisTorque(model, data, qd);
  if (parts.inertia || parts.operational_space || parts.dynamic_manipulability) {
    computeInertiaMatrix(model, data);
    factorizeInertia(data);
  }
  computeManipulability(data);
  if (parts.operational_space) computeOperationalSpace(data, settings);
  if (parts.dynamic_manipulability) computeDynamicManipulability(data);
}

}  // namespace teleloco
