#include "sim_hal/world/wheel_drive.h"

#include <algorithm>
#include <cmath>

namespace teleloco::sim {

WheelDrive::WheelDrive(const DriveSettings& settings, double step)
    : speed_max_(settings.wheel_speed_max),
      max_change_(settings.wheel_accel_max * step),
      alpha_(1.0 - std::exp(-step / settings.time_constant)) {}

void WheelDrive::setCommand(const WheelSpeeds& command) {
  for (int i = 0; i < 4; ++i) {
    const double c = std::isfinite(command(i)) ? command(i) : 0.0;
    command_(i) = std::clamp(c, -speed_max_, speed_max_);
  }
}

void WheelDrive::update() {
  for (int i = 0; i < 4; ++i) {
    const double lag = alpha_ * (command_(i) - speeds_(i));
    const double change = std::clamp(lag, -max_change_, max_change_);
    speeds_(i) = std::clamp(speeds_(i) + change, -speed_max_, speed_max_);
  }
}

}  // namespace teleloco::sim
