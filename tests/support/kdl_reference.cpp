#include "tests/support/kdl_reference.h"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <stdexcept>

namespace teleloco::test {

struct KdlReference::Solvers {
  KDL::Chain chain;
  KDL::Vector gravity;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac;
  std::unique_ptr<KDL::ChainJntToJacDotSolver> jac_dot;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  std::unique_ptr<KDL::ChainIdSolver_RNE> id;
  KDL::JntArray q{kDof}, qd{kDof}, qdd{kDof}, g{kDof}, c{kDof}, tau{kDof};
  KDL::JntArrayVel q_qd{kDof};
  KDL::Jacobian J{kDof};
  KDL::JntSpaceInertiaMatrix H{kDof};
  KDL::Twist jdot_qd;
  KDL::Frame frame;
  KDL::Wrenches wrenches;
};

namespace {
void load(const VecN& v, KDL::JntArray& out) {
  for (int i = 0; i < kDof; ++i) out(static_cast<unsigned>(i)) = v(i);
}
Pose toPose(const KDL::Frame& f) {
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = f.M(r, c);
    p.p(r) = f.p(r);
  }
  return p;
}
}  // namespace

KdlReference::KdlReference(const std::string& urdf_path, const std::string& root,
                           const std::string& tip, const Vec3& gravity)
    : s_(std::make_unique<Solvers>()) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(urdf_path, tree)) {
    throw std::runtime_error("KDL could not parse " + urdf_path);
  }
  if (!tree.getChain(root, tip, s_->chain)) throw std::runtime_error("KDL: no chain");
  if (s_->chain.getNrOfJoints() != kDof) throw std::runtime_error("KDL: wrong joint count");
  s_->gravity = KDL::Vector(gravity.x(), gravity.y(), gravity.z());
  s_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(s_->chain);
  s_->jac = std::make_unique<KDL::ChainJntToJacSolver>(s_->chain);
  s_->jac_dot = std::make_unique<KDL::ChainJntToJacDotSolver>(s_->chain);
  s_->dyn = std::make_unique<KDL::ChainDynParam>(s_->chain, s_->gravity);
  s_->id = std::make_unique<KDL::ChainIdSolver_RNE>(s_->chain, s_->gravity);
  s_->wrenches.resize(s_->chain.getNrOfSegments());
}

KdlReference::~KdlReference() = default;

void KdlReference::compute(const VecN& q, const VecN& qd, KdlResult& out) {
  Solvers& s = *s_;
  load(q, s.q);
  load(qd, s.qd);
  s.q_qd.q = s.q;
  s.q_qd.qdot = s.qd;
  s.fk->JntToCart(s.q, s.frame);
  s.jac->JntToJac(s.q, s.J);
  s.jac_dot->JntToJacDot(s.q_qd, s.jdot_qd);
  s.dyn->JntToGravity(s.q, s.g);
  s.dyn->JntToCoriolis(s.q, s.qd, s.c);
  s.dyn->JntToMass(s.q, s.H);
  out.tip = toPose(s.frame);
  out.J = s.J.data;
  for (int r = 0; r < 3; ++r) {
    out.Jdot_qd(r) = s.jdot_qd.vel(r);
    out.Jdot_qd(r + 3) = s.jdot_qd.rot(r);
  }
  out.g = s.g.data;
  out.c = s.c.data;
  out.H = s.H.data;
}

Pose KdlReference::segmentPose(const VecN& q, int segment) {
  load(q, s_->q);
  s_->fk->JntToCart(s_->q, s_->frame, segment + 1);
  return toPose(s_->frame);
}

int KdlReference::segmentCount() const { return static_cast<int>(s_->chain.getNrOfSegments()); }

VecN KdlReference::inverseDynamics(const VecN& q, const VecN& qd, const VecN& qdd) {
  load(q, s_->q);
  load(qd, s_->qd);
  load(qdd, s_->qdd);
  for (auto& w : s_->wrenches) w = KDL::Wrench::Zero();
  if (s_->id->CartToJnt(s_->q, s_->qd, s_->qdd, s_->wrenches, s_->tau) < 0) {
    throw std::runtime_error("KDL inverse dynamics failed");
  }
  return s_->tau.data;
}

}  // namespace teleloco::test
