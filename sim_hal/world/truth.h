#pragma once
/// @file truth.h
/// The simulated world's ground truth after a physics step, world frame W (z up, floor z = 0).
/// The synthetic operator perceives it (with its own delay) and the experiments' referees score
/// it; the controller never sees it — it gets only what the HAL devices report.

#include "control/model/types.h"

namespace teleloco::sim {

struct WorldTruth {
  double time = 0.0;                 ///< simulated time [s]
  Pose follower_tip;                 ///< follower's tip (flange) pose in W
  Vec6 follower_tip_twist = Vec6::Zero();  ///< its (v, ω) in W [m/s, rad/s]
  /// Base frame (on the floor under the box centre) x, y [m] and yaw [rad] in W; the yaw is
  /// continuous (not wrapped to ±π).
  Vec3 base_pose = Vec3::Zero();
  Vec3 base_twist = Vec3::Zero();    ///< v_x, v_y in W [m/s], ω_z [rad/s]
  Pose arm_root;                     ///< the follower arm's root frame in W (moves with the base)
  VecN follower_q = VecN::Zero();    ///< [rad]
  Pose handle;                       ///< the leader's handle (its flange) in W
  Vec6 handle_twist = Vec6::Zero();  ///< [m/s, rad/s]
  Pose leader_root;                  ///< the leader arm's root frame in W (fixed stand)
};

}  // namespace teleloco::sim
