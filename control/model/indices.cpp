#include "control/model/indices.h"

#include "control/model/cholesky.h"
#include "control/model/dynamics.h"
#include "control/model/unroll.h"

namespace teleloco {
void computeManipulability(Data& data) {
  Mat6 jjt;
  lowerProductTranspose(data.J, data.J, jjt);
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
  data.grad_m = data.m * jacobianDerivativeContraction(data, W);
}

VecN jacobianDerivativeContraction(const Data& data, const Jacobian& W) {
  // ⟨W, ∂J/∂q_k⟩ splits into columns i ≥ k, where ∂J_i = z_k × J_i, giving z_k · Σ_{i≥k} u_i
  // with u_i = J_v,i × W_v,i + J_ω,i × W_ω,i; and columns i < k, where only the tip moves,
  // giving J_v,k · Σ_{i<k} W_v,i × z_i.
  Vec3 suffix = Vec3::Zero();
  std::array<Vec3, kDof> suffix_sum;
  TELELOCO_UNROLL
  for (int i = kDof - 1; i >= 0; --i) {
    suffix += data.J.col(i).head<3>().cross(W.col(i).head<3>()) +
              data.J.col(i).tail<3>().cross(W.col(i).tail<3>());
    suffix_sum[static_cast<std::size_t>(i)] = suffix;
  }
  VecN out;
  Vec3 prefix = Vec3::Zero();
  TELELOCO_UNROLL
  for (int k = 0; k < kDof; ++k) {
    const auto l = static_cast<std::size_t>(k);
    out(k) = data.z[l].dot(suffix_sum[l]) + data.J.col(k).head<3>().dot(prefix);
    prefix += W.col(k).head<3>().cross(data.z[l]);
  }
  return out;
}

VecN dynamicManipulabilityGradient(const Model& model, const Data& data) {
  Mat6 weighted;
  weighted.noalias() = data.JHinv * data.JHinv.transpose();  // B Bᵀ
  Mat6 L;
  if (data.m_dyn <= 0.0 || !choleskyFactor<6>(weighted, L)) return VecN::Zero();
  Mat6 weighted_inv;
  choleskyInverse<6>(L, weighted_inv);
  const Jacobian W = weighted_inv * data.JHinv;  // (B Bᵀ)⁻¹ B
  const Jacobian U = W * data.Hinv;
  const MatN V = data.JHinv.transpose() * U;
  const MatN V_sym = V + V.transpose();
  const VecN through_J = jacobianDerivativeContraction(data, U);
  // ∂H/∂q_k from the Coriolis factorisation at q̇ = e_k: bodies from k on turn about axis k.
  std::array<Vec3, kDof> omega;
  std::array<Vec3, kDof> v_joint;
  MatN C_k;
  VecN gradient;
  TELELOCO_UNROLL
  for (int k = 0; k < kDof; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    TELELOCO_UNROLL
    for (std::size_t j = 0; j < kDof; ++j) {
      omega[j] = j >= kk ? data.z[kk] : Vec3::Zero();
      v_joint[j] = j > kk ? Vec3(data.z[kk].cross(data.oMi[j].p - data.oMi[kk].p)) : Vec3::Zero();
    }
    coriolisMatrix(model, data, omega, v_joint, C_k);
    gradient(k) = data.m_dyn * (through_J(k) - V_sym.cwiseProduct(C_k).sum());
  }
  return gradient;
}

void computeDynamicManipulability(Data& data) {
  Mat6 weighted;
  lowerProductTranspose(data.JHinv, data.JHinv, weighted);  // J H⁻¹ H⁻ᵀ Jᵀ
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
