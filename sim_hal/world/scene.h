#pragma once
/// @file scene.h
/// The two experiments' scenes (paper Sec. III): where everything stands, the path-tracking
/// table with its circle (Fig. 4) and the target-selection conveyor (Fig. 2). Pure geometry and
/// kinematics — no ODE — so that the world builder, the synthetic operator and the referees all
/// read the same placements. World frame W: z up, floor z = 0.

#include <array>
#include <cstddef>

#include "control/metrics/metrics.h"
#include "control/model/types.h"

namespace teleloco::sim {

/// A horizontal circle (its plane's normal is W's z).
struct Circle {
  Vec3 centre = Vec3::Zero();  ///< [m], W
  double radius = 0.1;         ///< [m]
};

struct TableScene {
  Vec3 table_centre = Vec3::Zero();  ///< centre of the table's box [m], W
  Vec3 table_size = Vec3::Zero();    ///< box extents x, y, z [m]
  Circle path;                       ///< the path to draw (Fig. 4), just above the top
  Vec3 base_goal = Vec3::Zero();     ///< x, y [m], yaw [rad] in W where the operator parks
};

/// A belt running along W's y axis; targets are disks marked on its surface.
struct ConveyorSettings {
  double belt_x = 0.68;          ///< belt centre line, x in W [m]
  double belt_y = 0.0;           ///< middle of the belt's visible run, y in W [m]
  double width = 0.35;           ///< along x [m]
  double surface_height = 0.58;  ///< belt top, z in W [m]
  double speed = 0.28;           ///< [m/s] (paper); the belt moves towards −y
  double spacing = 0.2;          ///< between consecutive targets along the belt [m]; the
                                 ///< belt's run is Conveyor::kCapacity × spacing long
  double radius_green = 0.05;    ///< the biggest, 1 pt [m]
  double radius_yellow = 0.035;  ///< 2 pts [m]
  double radius_red = 0.025;     ///< the smallest, 3 pts [m]
};

struct SceneLayout {
  Vec3 base_start = Vec3::Zero();   ///< x, y [m], yaw [rad] in W
  Pose arm_mount;                   ///< follower arm root in the base frame (origin on the floor)
  VecN follower_q0 = VecN::Zero();  ///< [rad]
  Pose leader_root;                 ///< the leader's stand in W
  VecN leader_q0 = VecN::Zero();    ///< [rad]
  TableScene table;
  ConveyorSettings conveyor;
};

/// Experiment 2: the base starts about 2 m from the table; the circle (radius 0.10 m) lies
/// 0.02 m above the table top, in front of the arm when the base is parked at base_goal.
SceneLayout pathTrackingLayout();
/// Experiment 1: the base starts in place, the belt in front of the arm.
SceneLayout targetSelectionLayout();

struct ConveyorTarget {
  TargetColour colour = TargetColour::kGreen;
  double radius = 0.0;         ///< [m]
  Vec3 centre = Vec3::Zero();  ///< on the belt surface [m], W
  bool consumed = false;       ///< hit already (it stays dark until it loops round)
};

struct TouchResult {
  bool hit = false;                            ///< false: a wrong touch
  TargetColour colour = TargetColour::kGreen;  ///< valid if hit
  int index = -1;                              ///< the target hit, or −1
};

/// The belt and its targets: a fixed pattern repeating along a loop as long as the visible run;
/// positions are a pure function of time, so a run is reproducible. A target that leaves the
/// run downstream re-enters upstream as a fresh one (consumed cleared).
class Conveyor {
 public:
  static constexpr std::size_t kCapacity = 16;  ///< targets on the loop (two patterns of 8)
  using Targets = std::array<ConveyorTarget, kCapacity>;

  explicit Conveyor(const ConveyorSettings& settings);

  /// Moves the targets to their positions at time t [s] (any order of calls; allocation-free).
  void update(double t);
  /// A touch of the tip at tip_world (its x, y count): a hit consumes the target.
  TouchResult touch(const Vec3& tip_world);

  const Targets& targets() const { return targets_; }
  const ConveyorSettings& settings() const { return settings_; }
  /// Belt velocity in W [m/s].
  Vec3 velocity() const { return Vec3(0.0, -settings_.speed, 0.0); }
  /// The belt's run along y [m] (kCapacity × spacing); it spans belt_y ± length()/2.
  double length() const { return static_cast<double>(kCapacity) * settings_.spacing; }
  /// Whether a point's x, y lie on the belt's surface.
  bool onBelt(const Vec3& p) const;
  /// Points of a colour (Table I).
  static int points(TargetColour colour);

 private:
  ConveyorSettings settings_;
  Targets targets_{};
  std::array<long, kCapacity> lap_{};  // loops completed; a new lap makes the target fresh
};

}  // namespace teleloco::sim
