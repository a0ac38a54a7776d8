#include "control/model/operational_space.h"

#include "control/model/cholesky.h"

namespace teleloco {

void computeOperationalSpace(Data& data, const OperationalSpaceSettings& settings) {
  Mat6 inverse_inertia;  // J H⁻¹ Jᵀ (its lower triangle), then damped
  lowerProductTranspose(data.JHinv, data.J, inverse_inertia);
  double damping = 0.0;
  if (data.m < settings.manipulability_threshold) {
    const double ratio = 1.0 - data.m / settings.manipulability_threshold;
    damping = settings.max_damping * ratio * ratio;
  }
  const Vec6 undamped = inverse_inertia.diagonal();
  inverse_inertia.diagonal() = undamped.array() + damping;
  Mat6 L;
  if (!choleskyFactor<6>(inverse_inertia, L)) {
    // Rank lost numerically while m is still above the threshold: take the full damping.
    damping = settings.max_damping;
    inverse_inertia.diagonal() = undamped.array() + damping;
    if (!choleskyFactor<6>(inverse_inertia, L)) return;
  }
  data.lambda_damping = damping;
  choleskyInverse<6>(L, data.Lambda);
  // Jbarᵀ = Λ J H⁻¹ first: both products then run down contiguous columns.
  Jacobian Jbar_t;
  Jbar_t.noalias() = data.Lambda * data.JHinv;
  data.Jbar = Jbar_t.transpose();
  data.N.setIdentity();
  data.N.noalias() -= data.J.transpose() * Jbar_t;
}

void computeOperationalCoriolis(Data& data) {
  Jacobian coupling = -data.Jdot;
  coupling.noalias() += data.JHinv * data.C;
  Jacobian weighted;
  weighted.noalias() = data.Lambda * coupling;
  data.C_X.noalias() = weighted * data.Jbar;
}

}  // namespace teleloco
