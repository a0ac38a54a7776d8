#include "sim_hal/world/scene.h"

#include <cmath>

namespace teleloco::sim {

namespace {

// Both arms sit in a comfortable configuration with the flange pointing down, about 0.1 m above
// the work surfaces below (flange at (0.552, 0, 0.292) in the arm's root frame).
VecN comfortablePosture() {
  VecN q;
  q << 0.0, 0.2, 0.0, -2.2, 0.0, 2.4, 0.785;
  return q;
}

SceneLayout commonLayout() {
  SceneLayout layout;
  layout.arm_mount.p = Vec3(0.15, 0.0, 0.40);
  layout.follower_q0 = comfortablePosture();
  layout.leader_root.p = Vec3(-1.5, -1.5, 0.8);  // away from the follower's path
  layout.leader_q0 = comfortablePosture();
  return layout;
}

// The fixed pattern of 8 (Fig. 2): colours and lateral offsets from the belt's centre line.
constexpr std::size_t kPatternLength = 8;
constexpr std::array<TargetColour, kPatternLength> kPatternColour = {
    TargetColour::kGreen, TargetColour::kYellow, TargetColour::kRed,   TargetColour::kGreen,
    TargetColour::kRed,   TargetColour::kYellow, TargetColour::kGreen, TargetColour::kYellow};
constexpr std::array<double, kPatternLength> kPatternOffset = {-0.06, 0.07,  -0.02, 0.08,
                                                               0.03,  -0.08, 0.0,   0.05};

}  // namespace

SceneLayout pathTrackingLayout() {
  SceneLayout layout = commonLayout();
  layout.base_start = Vec3(0.0, -0.4, 0.35);
  // Parked at x = 2.0 facing +x, the arm root is at (2.15, 0, 0.40) and the circle 0.5 m ahead
  // of it, where the flange reaches it pointing down; the table's near edge clears the base's
  // front (x = 2.42).
  layout.table.base_goal = Vec3(2.0, 0.0, 0.0);
  layout.table.table_size = Vec3(0.6, 1.0, 0.58);
  layout.table.table_centre = Vec3(2.75, 0.0, 0.29);
  layout.table.path.centre = Vec3(2.65, 0.0, 0.60);
  layout.table.path.radius = 0.10;
  return layout;
}

SceneLayout targetSelectionLayout() {
  SceneLayout layout = commonLayout();
  layout.base_start = Vec3::Zero();
  layout.table.base_goal = layout.base_start;
  return layout;
}

Conveyor::Conveyor(const ConveyorSettings& settings) : settings_(settings) {
  for (std::size_t i = 0; i < kCapacity; ++i) {
    const std::size_t k = i % kPatternLength;
    ConveyorTarget& target = targets_[i];
    target.colour = kPatternColour[k];
    target.radius = target.colour == TargetColour::kGreen    ? settings_.radius_green
                    : target.colour == TargetColour::kYellow ? settings_.radius_yellow
                                                             : settings_.radius_red;
    lap_[i] = 0;
  }
  update(0.0);
}

void Conveyor::update(double t) {
  const double loop = length();
  const double upstream = settings_.belt_y + 0.5 * loop;
  for (std::size_t i = 0; i < kCapacity; ++i) {
    // Distance travelled from the upstream end: target i starts i spacings downstream.
    const double travelled = static_cast<double>(i) * settings_.spacing + settings_.speed * t;
    const double laps = std::floor(travelled / loop);
    const long lap = static_cast<long>(laps);
    ConveyorTarget& target = targets_[i];
    if (lap != lap_[i]) {
      target.consumed = false;  // it re-enters upstream fresh
      lap_[i] = lap;
    }
    target.centre = Vec3(settings_.belt_x + kPatternOffset[i % kPatternLength],
                         upstream - (travelled - laps * loop), settings_.surface_height);
  }
}

bool Conveyor::onBelt(const Vec3& p) const {
  return std::abs(p.x() - settings_.belt_x) <= 0.5 * settings_.width &&
         std::abs(p.y() - settings_.belt_y) <= 0.5 * length();
}

TouchResult Conveyor::touch(const Vec3& tip_world) {
  TouchResult result;
  if (!onBelt(tip_world)) return result;
  for (std::size_t i = 0; i < kCapacity; ++i) {
    ConveyorTarget& target = targets_[i];
    if (target.consumed) continue;
    if ((tip_world - target.centre).head<2>().norm() <= target.radius) {
      target.consumed = true;
      result.hit = true;
      result.colour = target.colour;
      result.index = static_cast<int>(i);
      return result;
    }
  }
  return result;  // unmarked belt, or a target already hit
}

int Conveyor::points(TargetColour colour) {
  switch (colour) {
    case TargetColour::kRed:
      return 3;
    case TargetColour::kYellow:
      return 2;
    case TargetColour::kGreen:
      return 1;
  }
  return 0;
}

}  // namespace teleloco::sim
