#include "control/model/update.h"

#include "control/model/dynamics.h"
#include "control/model/indices.h"
#include "control/model/kinematics.h"

namespace teleloco {

void updateModel(const Model& model, Data& data, const VecN& q, const VecN& qd,
                 const OperationalSpaceSettings& settings) {
  forwardKinematics(model, data, q);
  computeJacobian(data);
  computeVelocities(data, qd);
  computeGravity(model, data);
  computeCoriolisTorque(model, data, qd);
  computeInertiaMatrix(model, data);
  factorizeInertia(data);
  computeManipulability(data);
  computeOperationalSpace(data, settings);
  computeDynamicManipulability(data);
}

}  // namespace teleloco
