#include "sim_hal/operator/path_tracking_referee.h"

#include <cmath>
#include <numbers>

namespace teleloco::sim {

PathTrackingReferee::PathTrackingReferee(const Circle& circle,
                                         const PathTrackingRefereeSettings& settings)
    : circle_(circle), settings_(settings), metrics_(circle.centre, circle.radius, Vec3::UnitZ()) {}

double PathTrackingReferee::turns() const {
  return std::abs(unwrapped_) / (2.0 * std::numbers::pi);
}

void PathTrackingReferee::observe(const WorldTruth& truth, double manipulability, double dt) {
  if (done_) return;
  const Vec3& tip = truth.follower_tip.p;
  const Vec3 d = tip - circle_.centre;
  const double angle = std::atan2(d.y(), d.x());
  if (!drawing_) {
    const bool near_path = std::abs(metrics_.radialError(tip)) < settings_.start_distance;
    const bool in_plane = std::abs(d.z()) < settings_.plane_tolerance;
    if (near_path && in_plane) {
      drawing_ = true;
      t_start_ = truth.time;
      last_angle_ = angle;
    }
  }
  if (drawing_) {
    metrics_.add(tip, manipulability, dt);
    double step = angle - last_angle_;
    if (step > std::numbers::pi) step -= 2.0 * std::numbers::pi;
    if (step < -std::numbers::pi) step += 2.0 * std::numbers::pi;
    unwrapped_ += step;
    last_angle_ = angle;
    t_draw_ = truth.time - t_start_;
  }
  t_task_ = truth.time;
  if (drawing_ && turns() >= settings_.turns) {
    done_ = true;
  } else if (truth.time > settings_.timeout) {
    passed_timeout_ = true;
  }
}

}  // namespace teleloco::sim
