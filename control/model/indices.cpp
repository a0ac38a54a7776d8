#include "control/model/indices.h"

#include "control/model/cholesky.h"

namespace teleloco {
void computeManipulability(Data& data) {
  Mat6 jjt;
  jjt.noalias() = data.J * data.J.transpose();
  Mat6 L;
  if (!choleskyFactor<6>(jjt, L)) {
    data.m = 0.0;
    data.grad_m.setZero();
    return;
  }
  data.m = sqrtDeterminant<6>(L);
  Mat6 jjt_inv;
  choleskyInverse<6>(L, jjt_inv);
  Jacobian W;
  W.noalias() = jjt_inv * data.J;  // (J Jᵀ)⁻¹ J

  // ⟨W, ∂J/∂q_k⟩ splits into columns i ≥ k, where ∂J_i = z_k × J_i, giving z_k · Σ_{i≥k} u_i
  // with u_i = J_v,i × W_v,i + J_ω,i × W_ω,i; and columns i < k, where only the tip moves,
  // giving J_v,k · Σ_{i<k} W_v,i × z_i.
  Vec3 suffix = Vec3::Zero();
  std::array<Vec3, kDof> suffix_sum;
  for (int i = kDof - 1; i >= 0; --i) {
    suffix += data.J.col(i).head<3>().cross(W.col(i).head<3>()) +
              data.J.col(i).tail<3>().cross(W.col(i).tail<3>());
    suffix_sum[static_cast<std::size_t>(i)] = suffix;
  }
  Vec3 prefix = Vec3::Zero();
  for (int k = 0; k < kDof; ++k) {
    const auto l = static_cast<std::size_t>(k);
    data.grad_m(k) = data.m * (data.z[l].dot(suffix_sum[l]) + data.J.col(k).head<3>().dot(prefix));
    prefix += W.col(k).head<3>().cross(data.z[l]);
  }
}

void computeDynamicManipulability(Data& data) {
  Mat6 weighted;
  weighted.noalias() = data.JHinv * data.JHinv.transpose();  // J H⁻¹ H⁻ᵀ Jᵀ
  Mat6 L;
  data.m_dyn = choleskyFactor<6>(weighted, L) ? sqrtDeterminant<6>(L) : 0.0;
}

double jointVelocityIndex(const Model& model, const VecN& qd) {
  return (qd.array().square() / model.qd_max.array()).sum();
}

VecN midRange(const Model& model) { return 0.5 * (model.q_min + model.q_max); }

VecN jointRangeDeviation(const Model& model, const VecN& q, const VecN& q_bar) {
  return ((q - q_bar).array() / (0.5 * (model.q_max - model.q_min)).array()).matrix();
}

double jointRangeAvailability(const Model& model, const VecN& q, const VecN& q_bar) {
  return jointRangeDeviation(model, q, q_bar).squaredNorm();
}

}  // namespace teleloco
