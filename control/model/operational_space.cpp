#include "control/model/operational_space.h"

namespace teleloco {

void computeOperationalSpace(Data& data, const OperationalSpaceSettings& settings) {
  Mat6 inverse_inertia;
  inverse_inertia.noalias() = data.JHinv * data.J.transpose();
  double damping = 0.0;
  if (data.m < settings.manipulability_threshold) {
    const double ratio = 1.0 - data.m / settings.manipulability_threshold;
    damping = settings.max_damping * ratio * ratio;
  }
  Eigen::LLT<Mat6> llt(inverse_inertia + damping * Mat6::Identity());
  if (llt.info() != Eigen::Success) {
    // Rank lost numerically while m is still above the threshold: take the full damping.
    damping = settings.max_damping;
    llt.compute(inverse_inertia + damping * Mat6::Identity());
  }
  data.lambda_damping = damping;
  data.Lambda = llt.solve(Mat6::Identity());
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
