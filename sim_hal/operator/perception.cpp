#include "sim_hal/operator/perception.h"

#include <algorithm>

namespace teleloco::sim {

DelayedPerception::DelayedPerception(double delay) : delay_(std::clamp(delay, 0.0, 0.5)) {}

Percept DelayedPerception::look(double now, HumanNoise& noise, double sigma_position,
                                double sigma_yaw) const {
  const WorldTruth& seen = perceived(now);
  Percept percept;
  percept.time = seen.time;
  percept.tip = seen.follower_tip.p + sigma_position * noise.gaussian3();
  percept.tip_R = seen.follower_tip.R;
  percept.tip_velocity = seen.follower_tip_twist.head<3>();
  percept.base = seen.base_pose;
  percept.base.head<2>() += sigma_position * noise.gaussian3().head<2>();
  percept.base.z() += sigma_yaw * noise.gaussian();
  percept.base_twist = seen.base_twist;
  return percept;
}

}  // namespace teleloco::sim
