#include <gtest/gtest.h>

#include "sim_hal/world/scene.h"

namespace teleloco::sim {
namespace {

TEST(Conveyor, TargetsMoveAtBeltSpeed) {
  Conveyor conveyor(ConveyorSettings{});
  EXPECT_DOUBLE_EQ(conveyor.settings().speed, 0.28);
  conveyor.update(1.0);
  const auto before = conveyor.targets();
  conveyor.update(1.5);
  int moved = 0;
  for (std::size_t i = 0; i < Conveyor::kCapacity; ++i) {
    const Vec3 d = conveyor.targets()[i].centre - before[i].centre;
    if (std::abs(d.y()) > 1.0) continue;  // this one looped round
    ++moved;
    EXPECT_NEAR(d.y(), -0.28 * 0.5, 1e-12);
    EXPECT_NEAR(d.x(), 0.0, 1e-12);
    EXPECT_NEAR(conveyor.targets()[i].centre.z(), conveyor.settings().surface_height, 1e-12);
  }
  EXPECT_GE(moved, static_cast<int>(Conveyor::kCapacity) - 1);
  EXPECT_LT((conveyor.velocity() - Vec3(0, -0.28, 0)).norm(), 1e-12);
}

TEST(Conveyor, TouchInsideADiskHitsItOnce) {
  Conveyor conveyor(ConveyorSettings{});
  conveyor.update(2.0);
  const ConveyorTarget target = conveyor.targets()[3];
  const Vec3 inside = target.centre + Vec3(0.7 * target.radius, 0.0, 0.005);
  const TouchResult first = conveyor.touch(inside);
  EXPECT_TRUE(first.hit);
  EXPECT_EQ(first.index, 3);
  EXPECT_EQ(first.colour, target.colour);
  EXPECT_TRUE(conveyor.targets()[3].consumed);
  const TouchResult second = conveyor.touch(inside);
  EXPECT_FALSE(second.hit);  // counted once: a consumed target is unmarked belt now
}

TEST(Conveyor, TouchOutsideIsWrong) {
  Conveyor conveyor(ConveyorSettings{});
  conveyor.update(0.7);
  const ConveyorTarget& target = conveyor.targets()[5];
  // Between two disks (spacing 0.2 m, radii ≤ 0.05 m), on the belt.
  const Vec3 between = target.centre + Vec3(0.0, 0.1, 0.0);
  EXPECT_TRUE(conveyor.onBelt(between));
  EXPECT_FALSE(conveyor.touch(between).hit);
  // Just outside its rim.
  EXPECT_FALSE(conveyor.touch(target.centre + Vec3(0.0, 1.05 * target.radius, 0.0)).hit);
  // Off the belt.
  const Vec3 off(conveyor.settings().belt_x + conveyor.settings().width, target.centre.y(), 0.5);
  EXPECT_FALSE(conveyor.onBelt(off));
  EXPECT_FALSE(conveyor.touch(off).hit);
  for (const ConveyorTarget& t : conveyor.targets()) EXPECT_FALSE(t.consumed);
}

TEST(Conveyor, ColoursSizesAndPoints) {
  const ConveyorSettings s;
  EXPECT_GT(s.radius_green, s.radius_yellow);
  EXPECT_GT(s.radius_yellow, s.radius_red);
  EXPECT_EQ(Conveyor::points(TargetColour::kGreen), 1);
  EXPECT_EQ(Conveyor::points(TargetColour::kYellow), 2);
  EXPECT_EQ(Conveyor::points(TargetColour::kRed), 3);
  Conveyor conveyor(s);
  int counts[3] = {0, 0, 0};
  for (const ConveyorTarget& t : conveyor.targets()) {
    ++counts[static_cast<int>(t.colour)];
    const double r = t.colour == TargetColour::kGreen    ? s.radius_green
                     : t.colour == TargetColour::kYellow ? s.radius_yellow
                                                         : s.radius_red;
    EXPECT_DOUBLE_EQ(t.radius, r);
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
}

TEST(Conveyor, PatternRepeatsDeterministicallyAndTargetsComeBackFresh) {
  Conveyor a(ConveyorSettings{});
  Conveyor b(ConveyorSettings{});
  const double loop_time = a.length() / a.settings().speed;
  a.update(3.3);
  b.update(3.3 + loop_time);
  for (std::size_t i = 0; i < Conveyor::kCapacity; ++i) {
    EXPECT_LT((a.targets()[i].centre - b.targets()[i].centre).norm(), 1e-9);
    EXPECT_EQ(a.targets()[i].colour, b.targets()[i].colour);
  }
  // The pattern of 8 repeats along the belt: target i + 8 is target i one pattern later.
  a.update(0.0);
  const double pattern_time = 8 * a.settings().spacing / a.settings().speed;
  Conveyor c(ConveyorSettings{});
  c.update(pattern_time);
  for (std::size_t i = 0; i + 8 < Conveyor::kCapacity; ++i) {
    EXPECT_EQ(a.targets()[i].colour, a.targets()[i + 8].colour);
    EXPECT_LT((c.targets()[i].centre - a.targets()[i + 8].centre).norm(), 1e-9);
  }
  // Consumed, then round the loop: fresh again; and every position stays on the belt's run.
  Conveyor d(ConveyorSettings{});
  d.update(1.0);
  ASSERT_TRUE(d.touch(d.targets()[0].centre).hit);
  for (double t = 1.0; t < 1.0 + 1.01 * loop_time; t += 0.01) {
    d.update(t);
    for (const ConveyorTarget& target : d.targets()) {
      EXPECT_LE(std::abs(target.centre.y() - d.settings().belt_y), 0.5 * d.length() + 1e-9);
    }
  }
  EXPECT_FALSE(d.targets()[0].consumed);
}

TEST(SceneLayout, PlacementsAreConsistent) {
  const SceneLayout path = pathTrackingLayout();
  const Vec3 start = path.base_start;
  const Vec3 goal = path.table.base_goal;
  EXPECT_GT((goal - start).head<2>().norm(), 1.5);  // the base starts remote
  EXPECT_DOUBLE_EQ(path.table.path.radius, 0.10);
  // The circle lies just above the table top.
  const double top = path.table.table_centre.z() + 0.5 * path.table.table_size.z();
  EXPECT_GT(path.table.path.centre.z(), top);
  EXPECT_LT(path.table.path.centre.z(), top + 0.05);
  // In front of the parked arm and within reach of a flange pointing down (< 0.75 m).
  const Vec3 root = Vec3(goal.x(), goal.y(), 0.0) + path.arm_mount.p;
  const double far = (path.table.path.centre - root).head<2>().norm() + path.table.path.radius;
  EXPECT_LT(far, 0.75);
  const SceneLayout targets = targetSelectionLayout();
  const Vec3 root2 = targets.base_start + targets.arm_mount.p;
  EXPECT_LT(targets.conveyor.belt_x + 0.5 * targets.conveyor.width - root2.x(), 0.75);
  EXPECT_GT(targets.conveyor.belt_x - 0.5 * targets.conveyor.width, 0.43);  // clears the base
}

}  // namespace
}  // namespace teleloco::sim
