#include "control/model/operational_space.h"

#include "control/model/cholesky.h"

namespace teleloco {

void computeOperationalSpace(Data& data, const OperationalSpaceSettings& settings) {
  Mat6 inverse_inertia;  // J H⁻¹ Jᵀ
  lowerProductTranspose(data.JHinv, data.J, inverse_inertia);
  double damping = 0.0;
  if (data.m < settings.manipulability_threshold) {
    const double ratio = 1.0 - data.m / settings.manipulability_threshold;
    damping = settings.max_damping * ratio * ratio;
  }
  Mat6 L;
  if (!choleskyFactor<6>(inverse_inertia + damping * Mat6::Identity(), L)) {
    // Rank lost numerically while m is still above the threshold: take the full damping.
    damping = settings.max_damping;
    if (!choleskyFactor<6>(inverse_inertia + damping * Mat6::Identity(), L)) return;
  }
  data.lambda_damping = damping;
  choleskyInverse<6>(L, data.Lambda);
  data.Jbar.noalias() = data.JHinv.transpose() * data.Lambda;
  data.N.setIdentity();
  data.N.noalias() -= data.J.transpose() * data.Jbar.transpose();
}

void computeOperationalCoriolis(Data& data) {
  Jacobian coupling = -data.Jdot;
  coupling.noalias() += data.JHinv * data.C;
  Jacobian weighted;
  weighted.noalias() = data.Lambda * coupling;
  data.C_X.noalias() = weighted * data.Jbar;
}

}  // namespace teleloco
