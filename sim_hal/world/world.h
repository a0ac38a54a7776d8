#pragma once
/// @file world.h
/// The one ODE world of the simulation, stepped at a fixed step that divides 1 ms:
/// - the follower: a mecanum base moving in the floor plane (wheel velocity commands through a
///   drive model with lag and limits) carrying the 7-DoF arm built from the same Model the
///   controller uses (bodies at the links' centres of mass, their inertias, revolute joints with
///   limits and viscous damping), driven by joint torques;
/// - the leader (optional): the same arm on a fixed stand, torque-driven, with a handle at its
///   flange that the operator's hand pushes with a wrench.
/// Built once at start-up (may throw std::invalid_argument with a clear message); step() and
/// every accessor are allocation-free.

#include <memory>

#include "control/base/mecanum.h"
#include "control/model/model.h"
#include "sim_hal/world/truth.h"

namespace teleloco::sim {

/// The base's drive model: each wheel's speed follows its command through a first-order lag,
/// with a wheel acceleration limit and a speed limit; the base follows the wheels' twist through
/// a velocity servo of bounded force (so the arm's reaction can disturb it, as on the robot).
struct DriveSettings {
  double time_constant = 0.05;       ///< wheel speed lag [s]
  double wheel_accel_max = 40.0;     ///< [rad/s²]
  double wheel_speed_max = 20.0;     ///< [rad/s]
  double force_max = 2000.0;         ///< servo force bound per planar axis [N]
  double torque_max = 800.0;         ///< servo torque bound about z [N·m]
};

struct WorldSettings {
  double step = 5e-4;                ///< physics step [s]; 1 ms must be a whole number of steps
  MecanumGeometry geometry{};
  DriveSettings drive{};
  double base_mass = 90.0;           ///< [kg]
  Vec3 base_size = Vec3(0.843, 0.524, 0.35);  ///< box footprint and height [m]
  Vec3 base_start = Vec3::Zero();    ///< x, y [m], yaw [rad] in W
  Pose arm_mount;                    ///< follower arm root in the base frame (base frame origin on the floor)
  VecN follower_q0 = VecN::Zero();   ///< initial follower joint positions [rad]
  bool with_leader = true;
  Pose leader_root;                  ///< leader arm root in W (the stand)
  VecN leader_q0 = VecN::Zero();     ///< [rad]
  double gravity = 9.81;             ///< [m/s²], along −z of W
};

class World {
 public:
  /// model: the arm (both arms use it); it must outlive the world.
  World(const Model& model, const WorldSettings& settings);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advances the physics by settings.step; the commands set below hold over the step.
  void step();
  double step_size() const;
  const WorldTruth& truth() const;

  // --- follower ---
  /// Joint torque command [N·m], held until changed; clamped to the model's τmax (non-finite
  /// → 0). The joints' viscous damping (model.damping) acts on top of it.
  void setFollowerTorque(const VecN& tau);
  const VecN& followerQ() const;                            ///< [rad] (continuous, not wrapped)
  const VecN& followerQd() const;                           ///< [rad/s]
  /// The torque applied last step [N·m]: the clamped command, without the damping.
  const VecN& followerTorque() const;
  void setWheelCommand(const WheelSpeeds& wheels);          ///< [rad/s]
  const WheelSpeeds& wheelSpeeds() const;                   ///< the drive model's wheel speeds [rad/s]

  // --- leader (only with_leader; without it the setters are ignored and the getters zero) ---
  void setLeaderTorque(const VecN& tau);
  const VecN& leaderQ() const;
  const VecN& leaderQd() const;
  const VecN& leaderTorque() const;
  /// The operator's hand: force [N] at the handle's origin and torque [N·m], both in W; held
  /// until changed.
  void setHandWrench(const Vec6& wrench);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace teleloco::sim
