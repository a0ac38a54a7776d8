#pragma once
/// @file tasks.h
/// The paper's tasks (Sec. II-B, II-C) as velocity-level least-squares rows ‖A q̇ − b‖² for the
/// HQP. Each builder writes a fixed-size block and allocates nothing.

#include "control/model/data.h"
#include "control/model/model.h"

namespace teleloco {

/// Rotation error as a rotation vector: log(R_desired R_actualᵀ) ∈ so(3), expressed in the root
/// frame, so that ω = K e turns R_actual towards R_desired along the shortest path. Exact and
/// smooth up to (excluding) a half turn; at a half turn it picks a valid axis.
Vec3 orientationError(const Mat3& R_desired, const Mat3& R_actual);

/// CLIK pose task (eq. 7): J q̇ = ẋ_d + K_p (x_d − x), rows linear then angular, root frame.
/// twist_desired is (v, ω) [m/s, rad/s]; gains per row [1/s].
void clikPoseTask(const Data& data, const Pose& desired, const Vec6& twist_desired,
                  const Vec6& gains, Jacobian& A, Vec6& b);

/// Position-only CLIK (the first three rows of the pose task).
void clikPositionTask(const Data& data, const Vec3& desired, const Vec3& velocity_desired,
                      const Vec3& gains, Eigen::Matrix<double, 3, kDof>& A, Vec3& b);

/// Orientation-only CLIK (the last three rows of the pose task).
void clikOrientationTask(const Data& data, const Mat3& desired, const Vec3& omega_desired,
                         const Vec3& gains, Eigen::Matrix<double, 3, kDof>& A, Vec3& b);

/// Joint range availability (eq. 8) as a velocity task: the demand q̇_i = −gain (q_i − q̄_i) makes
/// each joint's deviation decay with time constant 1/gain [s]; rows are scaled by 1/r_i (r_i the
/// half range), eq. 8's normalisation, so A = diag(1/r), b = −gain (q − q̄)/r. q̄ is mid-range or,
/// for the postural variant, a target posture.
void jointRangeTask(const Model& model, const VecN& q, const VecN& q_bar, double gain, MatN& A,
                    VecN& b);

/// Manipulability maximisation, eq. 15 in least-squares form:
/// ½Δt²(∇mᵀq̇)² − mΔt∇mᵀq̇ = ½(Δt∇mᵀq̇ − m)² − ½m², one row A = Δt ∇mᵀ, b = m — for eq. 16 too,
/// with m_d and its gradient. As printed the row asks m to double within one step, which no box
/// allows; weighted enough to matter, its answer saturates the box and turns with the sign of the
/// nullspace gradient: a relay at the acceleration bound (README, "The manipulability task").
/// ascent_gain k [rad²/s] caps the demand at the increase of a gradient-ascent step q̇ = k ∇m
/// over Δt: b = min(m, k Δt ‖∇m‖²), which vanishes with the gradient; k = ∞ is eq. 15 as printed.
void manipulabilityTask(double m, const VecN& gradient, double dt, double ascent_gain,
                        Eigen::Matrix<double, 1, kDof>& A, double& b);

/// Regularisation (eq. 10), weighted per joint by 1/sqrt(q̇max_i) so that ‖A q̇‖² is the joint
/// velocity index Ψ of eq. 9: A = diag(1/sqrt(q̇max)), b = 0.
void regularisationTask(const Model& model, MatN& A, VecN& b);

}  // namespace teleloco
