#include "sim_hal/operator/target_selection_referee.h"

namespace teleloco::sim {

TargetSelectionReferee::TargetSelectionReferee(Conveyor& conveyor,
                                               const TargetSelectionRefereeSettings& settings)
    : conveyor_(conveyor), settings_(settings) {}

void TargetSelectionReferee::observe(const WorldTruth& truth) {
  conveyor_.update(truth.time);
  if (done_) return;
  if (truth.time >= settings_.start_time + settings_.duration) {
    done_ = true;
    return;
  }
  const double height = truth.follower_tip.p.z() - conveyor_.settings().surface_height;
  if (height > settings_.rearm_height) armed_ = true;
  // Before the window opens the tip may move, but a touch there does not count.
  if (armed_ && height < settings_.touch_height) {
    armed_ = false;
    if (truth.time < settings_.start_time) return;
    ++touches_;
    const TouchResult result = conveyor_.touch(truth.follower_tip.p);
    if (result.hit) {
      score_.hit(result.colour);
    } else {
      score_.miss();
    }
  }
}

}  // namespace teleloco::sim
