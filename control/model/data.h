#pragma once
/// @file data.h
/// The preallocated workspace every per-tick algorithm writes into. One Data per Model user
/// (e.g. per arm); it is sized at compile time, so filling it never allocates. Quantities are
/// expressed in the root frame of the Model unless said otherwise.

#include <array>

#include "control/model/types.h"

namespace teleloco {

struct Data {
  // --- kinematics at q (forwardKinematics) ---
  VecN q = VecN::Zero();                ///< configuration the kinematics were computed at [rad]
  std::array<Pose, kDof> oMi;           ///< frame of body i in the root frame
  Pose oMtip;                           ///< tip frame in the root frame
  std::array<Vec3, kDof> z;             ///< joint axis i in the root frame (unit)
  std::array<Vec3, kDof> com;           ///< centre of mass of body i in the root frame [m]
  std::array<Mat3, kDof> inertia;       ///< inertia of body i about its CoM, root axes [kg·m²]
  Jacobian J = Jacobian::Zero();        ///< tip geometric Jacobian (reference point: tip origin)

  // --- velocity kinematics at (q, q̇) (computeVelocities) ---
  VecN qd = VecN::Zero();               ///< joint velocity used [rad/s]
  std::array<Vec3, kDof> omega;         ///< angular velocity of body i [rad/s]
  std::array<Vec3, kDof> v_joint;       ///< velocity of joint i's origin [m/s]
  Vec6 tip_twist = Vec6::Zero();        ///< tip (linear, angular) velocity = J q̇
  Jacobian Jdot = Jacobian::Zero();     ///< time derivative of J along q̇
  Vec6 Jdot_qd = Vec6::Zero();          ///< J̇ q̇ [m/s², rad/s²]

  // --- dynamics ---
  VecN tau = VecN::Zero();              ///< result of rnea() [N·m]
  VecN g = VecN::Zero();                ///< gravity torque g(q) [N·m]
  VecN c = VecN::Zero();                ///< Coriolis and centrifugal torque C(q, q̇) q̇ [N·m]
  MatN C = MatN::Zero();                ///< Coriolis matrix with Ḣ − 2C skew-symmetric
  MatN H = MatN::Zero();                ///< joint-space inertia matrix [kg·m²]
  MatN H_chol = MatN::Zero();           ///< lower Cholesky factor L of H = L Lᵀ
  bool H_factorized = false;            ///< false if H was not positive definite (bad model data)
  MatN Hinv = MatN::Zero();             ///< H⁻¹

  // --- operational space (computeOperationalSpace) ---
  Jacobian JHinv = Jacobian::Zero();    ///< J H⁻¹
  Mat6 Lambda = Mat6::Zero();           ///< Λ = (J H⁻¹ Jᵀ)⁻¹, damped near singularities
  double lambda_damping = 0.0;          ///< damping λ² that was applied to J H⁻¹ Jᵀ
  MatN6 Jbar = MatN6::Zero();           ///< dynamically consistent inverse H⁻¹ Jᵀ Λ
  MatN N = MatN::Identity();            ///< torque nullspace projector I − Jᵀ Λ J H⁻¹ (eq. 3)
  Mat6 C_X = Mat6::Zero();              ///< operational-space Coriolis matrix (eq. 2)

  // --- performance indices ---
  double m = 0.0;                       ///< manipulability sqrt(det(J Jᵀ)) (eq. 11)
  VecN grad_m = VecN::Zero();           ///< ∂m/∂q (analytic)
  double m_dyn = 0.0;                   ///< dynamic manipulability (eq. 16)
};

}  // namespace teleloco
