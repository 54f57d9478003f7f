// The Bullet collision world: AABBs with the margin model, contact tests, the gripper.

#include "rpn/envs/kitchen/collision_world.h"

#include <gtest/gtest.h>

namespace rpn::envs::kitchen {
namespace {

TEST(KitchenWorld, BoxesAreExactHullsInflated) {
  CollisionWorld w;
  // Boxes keep their exact extents (Bullet's box margin lies inside the box).
  const Aabb t = w.aabb(kTable);
  EXPECT_NEAR(t.hi.z, 0.0, 1e-9);
  EXPECT_NEAR(t.lo.z, -0.08, 1e-9);
  EXPECT_NEAR(t.lo.x, -0.8, 1e-9);
  const Aabb s = w.aabb_at(kServing1, Pose{{-0.45, 0.6, 0.0}, 0});
  EXPECT_NEAR(s.lo.x, -0.60, 1e-9);
  EXPECT_NEAR(s.hi.x, -0.30, 1e-9);
  EXPECT_NEAR(s.hi.z - s.lo.z, 0.01, 1e-9);
  // A convex hull's AABB is its vertex AABB plus 2 x the 1 mm margin (K-3).
  const Aabb o = w.aabb_at(kOrange, Pose{});
  EXPECT_NEAR(o.lo.z, -0.002, 1e-6);
  EXPECT_NEAR(o.hi.z, 0.0714 + 0.002, 1e-6);
  EXPECT_NEAR(o.extent().x, 0.0722 + 0.004, 1e-6);
}

TEST(KitchenWorld, RotatedAabbIsTheRotatedLocalBox) {
  CollisionWorld w;
  const Aabb a = w.aabb_at(kTray, Pose{{0, 0, 0}, 0});
  const Aabb b = w.aabb_at(kTray, Pose{{0, 0, 0}, 3.14159265358979 / 2});
  EXPECT_NEAR(a.extent().x, b.extent().y, 1e-6);
  EXPECT_NEAR(a.extent().y, b.extent().x, 1e-6);
}

TEST(KitchenWorld, ContactsFollowPoses) {
  CollisionWorld w;
  // Everything starts at the origin: the bodies overlap.
  EXPECT_TRUE(w.in_collision(kCabbage, kTomato));
  w.set_pose(kCabbage, Pose{{0.3, 0.3, 0.1}, 0});
  EXPECT_FALSE(w.in_collision(kCabbage, kTomato));
  EXPECT_FALSE(w.in_collision(kTomato, kCabbage));
  // A body resting 1 mm above the table's AABB top does not touch it; sunk 5 mm, it does.
  const Aabb local = w.aabb_at(kOrange, Pose{});
  w.set_pose(kOrange, Pose{{0.5, -0.3, 0.001 - local.lo.z}, 0.4});
  EXPECT_FALSE(w.in_collision(kOrange, kTable));
  w.set_pose(kOrange, Pose{{0.5, -0.3, -0.005 - local.lo.z}, 0.4});
  EXPECT_TRUE(w.in_collision(kOrange, kTable));
  const ObjectId ignore[] = {kTable};
  w.set_pose(kOrange, Pose{{0.5, -0.3, 0.3}, 0.4});
  EXPECT_FALSE(w.collides_with_any(kOrange, ignore));
}

TEST(KitchenWorld, GripperHasCollisionGeometry) {
  CollisionWorld w;
  for (int i = 1; i < kNumObjects; ++i) w.set_pose(ObjectId{i}, Pose{{0, 0, -1.0}, 0});
  const ObjectId table_only[] = {kCabbage};
  w.set_pose(kCabbage, Pose{{0.2, 0.2, 0.0}, 0});
  const Aabb cab = w.aabb(kCabbage);
  w.set_gripper(Pose{{0.2, 0.2, cab.hi.z - 0.01}, 0});  // palm inside the cabbage
  EXPECT_FALSE(w.gripper_collides_with_any(table_only));
  std::vector<ObjectId> ignore_table = {kTable};
  EXPECT_TRUE(w.gripper_collides_with_any(ignore_table));
  w.set_gripper(Pose{{0.2, 0.2, cab.hi.z + 0.05}, 0});
  EXPECT_FALSE(w.gripper_collides_with_any(ignore_table));
}

}  // namespace
}  // namespace rpn::envs::kitchen
