#include "sim_hal/world/world.h"

#include <cmath>
#include <cstdint>
#include <mutex>
#include <stdexcept>

#include <ode/ode.h>

#include "sim_hal/world/mecanum_floor.h"
#include "sim_hal/world/ode_arm.h"
#include "sim_hal/world/settings_check.h"
#include "sim_hal/world/wheel_drive.h"

namespace teleloco::sim {
namespace {

// World-wide constraint parameters. dWorldStep solves the small, tree-shaped LCP exactly, so
// the CFM is only a regulariser: ODE adds CFM/h (2e-7 at 2 kHz) to the diagonal of J M⁻¹ Jᵀ,
// whose entries are of order 1/m, 1/I ≈ 0.01–100, so the joints stay rigid and the dynamics
// unbiased (the tests' q̈ matches our model to 1e-5). ERP 0.2 removes a joint's numerical
// drift (O(h²ω²r) per step) within a few steps without the overshoot a larger value gives.
constexpr double kErp = 0.2;
constexpr double kCfm = 1e-10;
// Step arena reserved at once (bytes): well above what 15 bodies and 15 joints need, so the
// first dWorldStep's allocation is the last one (test StepAllocatesNothingAfterWarmUp).
constexpr unsigned kStepArenaReserve = 1U << 20;

void initOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  // Per-thread ODE data (idempotent); worlds may be built on any thread.
  if (dAllocateODEDataForThread(dAllocateMaskAll) == 0) {
    throw std::runtime_error("World: ODE could not allocate its per-thread data");
  }
}

Mat3 yawRotation(double yaw) {
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

struct World::Impl {
  Impl(const Model& m, const WorldSettings& s)
      : model(m), settings(s), drive(s.drive, s.step), floor(s.geometry) {}
  ~Impl() {
    if (world != nullptr) dWorldDestroy(world);  // destroys its bodies and joints too
  }

  void buildBase();
  void applyBaseServo();
  void readBase();
  void fillTruth();

  const Model& model;
  WorldSettings settings;
  WheelDrive drive;
  MecanumFloor floor;
  dWorldID world = nullptr;
  dBodyID base = nullptr;
  dJointID plane = nullptr;
  OdeArm follower;
  OdeArm leader;
  Vec6 hand_wrench = Vec6::Zero();
  VecN follower_cmd = VecN::Zero();
  VecN leader_cmd = VecN::Zero();
  VecN zero = VecN::Zero();  // leader state when there is no leader
  double yaw = 0.0;          // continuous (unwrapped) base yaw [rad]
  std::int64_t steps = 0;  // time = steps · step, so it does not accumulate round-off
  WorldTruth truth;
};

// The base body's ODE reference point sits on the floor (z = 0) under the box centre, i.e. at
// the base frame's origin. That is not the box's real CoM height, but with z and tilt held by
// the Plane2D joint the height of the CoM has no effect on the planar dynamics (mass and yaw
// inertia are unchanged), and Plane2D's drift correction pulls the body towards z = 0, so any
// other height would be dragged down.
void World::Impl::buildBase() {
  base = dBodyCreate(world);
  dMass m;
  dMassSetBoxTotal(&m, settings.base_mass, settings.base_size.x(), settings.base_size.y(),
                   settings.base_size.z());
  dBodySetMass(base, &m);
  yaw = settings.base_start.z();
  dBodySetPosition(base, settings.base_start.x(), settings.base_start.y(), 0.0);
  dMatrix3 R;
  toOde(yawRotation(yaw), R);
  dBodySetRotation(base, R);
  plane = dJointCreatePlane2D(world, nullptr);
  dJointAttach(plane, base, nullptr);
}

void World::Impl::applyBaseServo() {
  drive.update();
  const Vec3 twist_b = floor.bodyTwist(drive.speeds());
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  dJointSetPlane2DXParam(plane, dParamVel, c * twist_b.x() - s * twist_b.y());
  dJointSetPlane2DYParam(plane, dParamVel, s * twist_b.x() + c * twist_b.y());
  dJointSetPlane2DAngleParam(plane, dParamVel, twist_b.z());
}

// Plane2D holds ω_x = ω_y = 0 at the velocity level only and leaves the orientation's drift to
// the application (ODE's plane2d.cpp); we project it back onto a pure yaw every step.
void World::Impl::readBase() {
  const Mat3 R = fromOde(dBodyGetRotation(base));
  yaw += wrapAngle(std::atan2(R(1, 0), R(0, 0)) - yaw);
  dMatrix3 Rz;
  toOde(yawRotation(yaw), Rz);
  dBodySetRotation(base, Rz);
  const dReal* w = dBodyGetAngularVel(base);
  dBodySetAngularVel(base, 0.0, 0.0, w[2]);
}

void World::Impl::fillTruth() {
  truth.time = static_cast<double>(steps) * settings.step;
  const dReal* p = dBodyGetPosition(base);
  const dReal* v = dBodyGetLinearVel(base);
  const dReal* w = dBodyGetAngularVel(base);
  truth.base_pose = Vec3(p[0], p[1], yaw);
  truth.base_twist = Vec3(v[0], v[1], w[2]);
  const Pose base_pose{yawRotation(yaw), Vec3(p[0], p[1], 0.0)};
  truth.arm_root = base_pose * settings.arm_mount;
  truth.follower_tip = follower.tipPose();
  truth.follower_tip_twist = follower.tipTwist();
  truth.follower_q = follower.q();
  truth.leader_root = settings.leader_root;
  if (settings.with_leader) {
    truth.handle = leader.tipPose();
    truth.handle_twist = leader.tipTwist();
  }
}

World::World(const Model& model, const WorldSettings& settings) {
  validateWorldSettings(model, settings);
  initOdeOnce();
  impl_ = std::make_unique<Impl>(model, settings);
  Impl& s = *impl_;
  s.world = dWorldCreate();
  dWorldSetGravity(s.world, 0.0, 0.0, -settings.gravity);
  dWorldSetERP(s.world, kErp);
  dWorldSetCFM(s.world, kCfm);
  dWorldSetAutoDisableFlag(s.world, 0);
  const dWorldStepReserveInfo reserve{sizeof(dWorldStepReserveInfo), 1.2F, kStepArenaReserve};
  if (dWorldSetStepMemoryReservationPolicy(s.world, &reserve) == 0) {
    throw std::runtime_error("World: ODE could not reserve its step memory");
  }

  s.buildBase();
  dJointSetPlane2DXParam(s.plane, dParamFMax, settings.drive.force_max);
  dJointSetPlane2DYParam(s.plane, dParamFMax, settings.drive.force_max);
  dJointSetPlane2DAngleParam(s.plane, dParamFMax, settings.drive.torque_max);

  const Pose base_pose{yawRotation(s.yaw),
                       Vec3(settings.base_start.x(), settings.base_start.y(), 0.0)};
  s.follower.build(s.world, model, s.base, base_pose * settings.arm_mount, settings.follower_q0);
  if (settings.with_leader) {
    s.leader.build(s.world, model, nullptr, settings.leader_root, settings.leader_q0);
  }
  s.fillTruth();
}

World::~World() = default;

void World::step() {
  Impl& s = *impl_;
  s.applyBaseServo();
  s.follower.applyTorque(s.follower_cmd);
  if (s.settings.with_leader) {
    s.leader.applyTorque(s.leader_cmd);
    const Vec3 tip = s.leader.tipPose().p;
    const Vec6& f = s.hand_wrench;
    dBodyAddForceAtPos(s.leader.lastBody(), f(0), f(1), f(2), tip.x(), tip.y(), tip.z());
    dBodyAddTorque(s.leader.lastBody(), f(3), f(4), f(5));
  }
  dWorldStep(s.world, s.settings.step);
  ++s.steps;
  s.readBase();
  s.follower.readState();
  if (s.settings.with_leader) s.leader.readState();
  s.fillTruth();
}

double World::step_size() const { return impl_->settings.step; }
const WorldTruth& World::truth() const { return impl_->truth; }

void World::setFollowerTorque(const VecN& tau) { impl_->follower_cmd = tau; }
const VecN& World::followerQ() const { return impl_->follower.q(); }
const VecN& World::followerQd() const { return impl_->follower.qd(); }
const VecN& World::followerTorque() const { return impl_->follower.torque(); }
void World::setWheelCommand(const WheelSpeeds& wheels) { impl_->drive.setCommand(wheels); }
const WheelSpeeds& World::wheelSpeeds() const { return impl_->drive.speeds(); }

void World::setLeaderTorque(const VecN& tau) { impl_->leader_cmd = tau; }
const VecN& World::leaderQ() const {
  return impl_->settings.with_leader ? impl_->leader.q() : impl_->zero;
}
const VecN& World::leaderQd() const {
  return impl_->settings.with_leader ? impl_->leader.qd() : impl_->zero;
}
const VecN& World::leaderTorque() const {
  return impl_->settings.with_leader ? impl_->leader.torque() : impl_->zero;
}
void World::setHandWrench(const Vec6& wrench) {
  impl_->hand_wrench = wrench.allFinite() ? wrench : Vec6::Zero();
}

}  // namespace teleloco::sim
