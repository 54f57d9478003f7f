// Motion planning (docs/decisions.md K-7): RRT-Connect finds a path around an obstacle that the
// straight line hits.

#include "rpn/envs/kitchen/motion.h"

#include <gtest/gtest.h>

#include <vector>

namespace rpn::envs::kitchen {
namespace {

// A world with only the table and the pot at the origin; everything else far below.
void clear_scene(CollisionWorld& w) {
  for (int i = 1; i < kNumObjects; ++i) {
    w.set_pose(ObjectId{i}, Pose{{-3.0 + 0.4 * i, 5.0, -2.0}, 0});
  }
}

TEST(KitchenMotion, PathAroundAnObstacle) {
  CollisionWorld w;
  clear_scene(w);
  const Aabb local = w.aabb_at(kCabbage, Pose{});
  w.set_pose(kCabbage, Pose{{0, 0, 0.002 - local.lo.z}, 0});
  MotionQuery q;
  q.start = Pose{{-0.3, 0, 0.04}, 0};
  q.goal = Pose{{0.3, 0, 0.04}, 0};
  MotionPlannerOptions opt;
  opt.upper.z = 0.4;
  ASSERT_TRUE(opt.validate().ok());
  // The straight segment passes through the cabbage.
  EXPECT_FALSE(segment_free(w, q, q.start, q.goal, opt));
  const MotionPlan plan = plan_motion(w, q, opt, 7);
  ASSERT_EQ(plan.status, MotionStatus::kPlanned) << motion_status_name(plan.status);
  ASSERT_GE(plan.waypoints.size(), 3u);
  EXPECT_EQ(plan.waypoints.front(), q.start);
  EXPECT_NEAR(plan.waypoints.back().position.x, q.goal.position.x, 1e-9);
  EXPECT_TRUE(path_free(w, q, plan.waypoints, opt));
  // Every segment counts: the path and then straight back to the start through the cabbage.
  std::vector<Pose> there_and_back = plan.waypoints;
  there_and_back.push_back(q.start);
  EXPECT_FALSE(path_free(w, q, there_and_back, opt));
  // The gripper was restored, and the same seed gives the same path.
  const MotionPlan again = plan_motion(w, q, opt, 7);
  EXPECT_EQ(again.waypoints, plan.waypoints);
}

TEST(KitchenMotion, HeldObjectCountsAndDirectPathsAreDirect) {
  CollisionWorld w;
  clear_scene(w);
  MotionQuery q;
  q.start = Pose{{-0.3, 0.2, 0.3}, 0};
  q.goal = Pose{{0.3, 0.2, 0.3}, 1.0};
  MotionPlannerOptions opt;
  EXPECT_EQ(plan_motion(w, q, opt, 1).status, MotionStatus::kDirect);
  // Holding the tray (0.6 m long) low enough that it would sweep through the cabbage.
  const Aabb local = w.aabb_at(kCabbage, Pose{});
  w.set_pose(kCabbage, Pose{{0, 0.2, 0.002 - local.lo.z}, 0});
  q.start.position.z = q.goal.position.z = 0.16;
  q.goal.yaw = 0;
  q.held = kTray;
  q.held_in_ee = Pose{{0, 0, -0.02}, 0};
  EXPECT_EQ(plan_motion(w, q, opt, 1).status,
            MotionStatus::kDirect);  // the tray clears the 0.12 m cabbage
  q.held_in_ee = Pose{{0, 0, -0.1}, 0};
  EXPECT_FALSE(segment_free(w, q, q.start, q.goal, opt));
  const MotionPlan plan = plan_motion(w, q, opt, 3);
  ASSERT_TRUE(plan.ok()) << motion_status_name(plan.status);
  EXPECT_TRUE(path_free(w, q, plan.waypoints, opt));
  // A goal inside the cabbage is reported as such.
  q.goal.position = {0, 0.2, 0.05};
  EXPECT_EQ(plan_motion(w, q, opt, 3).status, MotionStatus::kGoalInCollision);
}

}  // namespace
}  // namespace rpn::envs::kitchen
