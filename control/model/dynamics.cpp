#include "control/model/dynamics.h"

#include "control/model/cholesky.h"
#include "control/model/unroll.h"

namespace teleloco {
namespace {

/// Newton–Euler in the root frame. a_root is the acceleration given to the (fixed) root:
/// −gravity to include gravity, zero to leave it out. Without joint accelerations (C q̇), the
/// q̈ terms are left out at compile time rather than multiplied by zeros.
template <bool with_qdd>
void newtonEuler(const Model& model, Data& data, const VecN& qd, const VecN& qdd,
                 const Vec3& a_root, VecN& tau) {
  std::array<Vec3, kDof> force;   // m a_c of body i
  std::array<Vec3, kDof> moment;  // I ω̇ + ω × I ω of body i, about its CoM
  Vec3 w = Vec3::Zero();
  Vec3 w_dot = Vec3::Zero();
  Vec3 a = a_root;  // acceleration of the previous joint origin
  Vec3 p_prev = Vec3::Zero();
  TELELOCO_UNROLL
  for (std::size_t i = 0; i < kDof; ++i) {
    const auto j = static_cast<Eigen::Index>(i);
    const Vec3& p = data.oMi[i].p;
    const Vec3& z = data.z[i];
    const Vec3 r = p - p_prev;
    a += w_dot.cross(r) + w.cross(w.cross(r));
    if constexpr (with_qdd) w_dot += z * qdd(j);
    w_dot += w.cross(z * qd(j));
    w += z * qd(j);
    const Vec3 rc = data.com[i] - p;
    const Vec3 a_com = a + w_dot.cross(rc) + w.cross(w.cross(rc));
    force[i] = model.body[i].mass * a_com;
    const Mat3& I = data.inertia[i];
    moment[i] = I * w_dot + w.cross(I * w);
    p_prev = p;
  }
  Vec3 f = Vec3::Zero();    // force transmitted through joint i+1
  Vec3 n = Vec3::Zero();    // moment transmitted through joint i+1, about its origin
  Vec3 p_next = Vec3::Zero();
  TELELOCO_UNROLL
  for (int i = kDof - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3& p = data.oMi[k].p;
    n += (p_next - p).cross(f);  // shift to joint i's origin (f is zero for the last body)
    n += moment[k] + (data.com[k] - p).cross(force[k]);
    f += force[k];
    tau(i) = data.z[k].dot(n);
    p_next = p;
  }
}

}  // namespace

void rnea(const Model& model, Data& data, const VecN& qd, const VecN& qdd) {
  newtonEuler<true>(model, data, qd, qdd, -model.gravity, data.tau);
}

void computeGravity(const Model& model, Data& data) {
  double mass = 0.0;
  Vec3 first_moment = Vec3::Zero();  // Σ m_j c_j over the subtree
  TELELOCO_UNROLL
  for (int i = kDof - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    mass += model.body[k].mass;
    first_moment += model.body[k].mass * data.com[k];
    const Vec3 lever = first_moment - mass * data.oMi[k].p;
    data.g(i) = data.z[k].dot(lever.cross(-model.gravity));
  }
}

void computeCoriolisTorque(const Model& model, Data& data, const VecN& qd) {
  newtonEuler<false>(model, data, qd, VecN::Zero(), Vec3::Zero(), data.c);
}

void computeInertiaMatrix(const Model& model, Data& data) {
  // Composite body of the subtree from i to the tip, about the root origin: mass, first moment
  // and rotational inertia. H(j, i) is the momentum it gets from a unit rate of joint i,
  // projected on joint j's motion.
  std::array<Vec3, kDof> origin_velocity;  // velocity of the root origin for unit rate of joint j
  TELELOCO_UNROLL
  for (std::size_t j = 0; j < kDof; ++j) origin_velocity[j] = data.oMi[j].p.cross(data.z[j]);

  double mass = 0.0;
  Vec3 first_moment = Vec3::Zero();
  Mat3 rot_inertia = Mat3::Zero();
  TELELOCO_UNROLL
  for (int i = kDof - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const double m = model.body[k].mass;
    const Vec3& c = data.com[k];
    mass += m;
    first_moment += m * c;
    rot_inertia += data.inertia[k] + m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());

    const Vec3& z = data.z[k];
    const Vec3& v = origin_velocity[k];
    const Vec3 angular = rot_inertia * z + first_moment.cross(v);
    const Vec3 linear = mass * v - first_moment.cross(z);
    TELELOCO_UNROLL
    for (int j = 0; j <= i; ++j) {
      const auto l = static_cast<std::size_t>(j);
      const double h = data.z[l].dot(angular) + origin_velocity[l].dot(linear);
      data.H(j, i) = h;
      data.H(i, j) = h;
    }
  }
}

void factorizeInertia(Data& data) {
  data.H_factorized = choleskyFactor<kDof>(data.H, data.H_chol);
  if (data.H_factorized) choleskyInverse<kDof>(data.H_chol, data.Hinv);
  data.JHinv.noalias() = data.J * data.Hinv;
}

void computeCoriolisMatrix(const Model& model, Data& data) {
  coriolisMatrix(model, data, data.omega, data.v_joint, data.C);
}

void coriolisMatrix(const Model& model, const Data& data, const std::array<Vec3, kDof>& omega,
                    const std::array<Vec3, kDof>& v_joint, MatN& C) {
  // C = Σ_i m_i J_vᵀ J̇_v + J_ωᵀ (I_i J̇_ω + [ω_i×] I_i J_ω) over the bodies' CoM Jacobians.
  C.setZero();
  std::array<Vec3, kDof> z_dot;
  TELELOCO_UNROLL
  for (std::size_t j = 0; j < kDof; ++j) z_dot[j] = omega[j].cross(data.z[j]);

  std::array<Vec3, kDof> jv;      // CoM Jacobian columns (linear) of body i
  std::array<Vec3, kDof> jv_dot;  // their time derivatives
  std::array<Vec3, kDof> rot;     // I ż_b + ω × I z_b
  TELELOCO_UNROLL
  for (int i = 0; i < kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3& c = data.com[k];
    const Vec3 v_com = v_joint[k] + omega[k].cross(c - data.oMi[k].p);
    const Mat3& I = data.inertia[k];
    const double m = model.body[k].mass;
    TELELOCO_UNROLL
    for (int b = 0; b <= i; ++b) {
      const auto l = static_cast<std::size_t>(b);
      const Vec3 lever = c - data.oMi[l].p;
      jv[l] = data.z[l].cross(lever);
      jv_dot[l] = z_dot[l].cross(lever) + data.z[l].cross(v_com - v_joint[l]);
      rot[l] = I * z_dot[l] + omega[k].cross(I * data.z[l]);
    }
    TELELOCO_UNROLL
    for (int a = 0; a <= i; ++a) {
      const auto la = static_cast<std::size_t>(a);
      TELELOCO_UNROLL
      for (int b = 0; b <= i; ++b) {
        const auto lb = static_cast<std::size_t>(b);
        C(a, b) += m * jv[la].dot(jv_dot[lb]) + data.z[la].dot(rot[lb]);
      }
    }
  }
}

}  // namespace teleloco
