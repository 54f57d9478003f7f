#pragma once
// Motion planning for the floating gripper (docs/decisions.md K-20, K-7): the gripper and the
// object it holds move through (x, y, z, yaw) without touching any other body. A straight segment
// is tried first (as the reference's birrt does); otherwise OMPL's RRT-Connect searches within the
// budget. Sampling draws from an rpn::Rng and the budget counts iterations, so a plan is
// reproducible for a seed; the wall-time budget is a safety net only.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/kitchen/geometry.h"
#include "rpn/envs/kitchen/objects.h"
#include "rpn/envs/kitchen/collision_world.h"

namespace rpn::envs::kitchen {

struct MotionPlannerOptions {
  int max_iterations = 3000;    // RRT-Connect iterations per query (deterministic budget)
  double time_budget_s = 30.0;  // wall-time cap per query, s (a safety net, K-7: if it fires,
                                // the result depends on the machine's load)
  double resolution_m = 0.01;   // collision-check spacing along a segment, m (yaw: 0.1 m/rad)
  Vec3 lower{-1.0, -1.0, 0.0};  // workspace bounds of the end effector, m
  Vec3 upper{1.0, 1.0, 1.2};
  Status validate() const;
};

struct MotionQuery {
  Pose start, goal;              // end-effector poses
  std::optional<ObjectId> held;  // the attached body, if any
  Pose held_in_ee;               // the held body's pose in the end-effector frame
  std::vector<ObjectId> ignore;  // bodies the gripper may touch (the one being grasped)
};

enum class MotionStatus : uint8_t {
  kDirect,
  kPlanned,
  kStartInCollision,
  kGoalInCollision,
  kNoPath
};
const char* motion_status_name(MotionStatus s);

struct MotionPlan {
  MotionStatus status = MotionStatus::kNoPath;
  std::vector<Pose> waypoints;  // start ... goal, each segment collision-free
  int iterations = 0;
  bool ok() const { return status == MotionStatus::kDirect || status == MotionStatus::kPlanned; }
};

// The pose of a held body for an end-effector pose.
Pose held_pose(const Pose& ee, const Pose& held_in_ee);
// Whether the gripper (and held body) at `ee` touches nothing outside `ignore`. Moves the
// gripper and held body in `world` (the caller restores them).
bool config_free(CollisionWorld& world, const MotionQuery& q, const Pose& ee);
// Whether the straight segment a -> b is collision-free at the options' resolution.
bool segment_free(CollisionWorld& world, const MotionQuery& q, const Pose& a, const Pose& b,
                  const MotionPlannerOptions& options);

// Whether every segment of the polyline `waypoints` is collision-free (segment_free each).
bool path_free(CollisionWorld& world, const MotionQuery& q, std::span<const Pose> waypoints,
               const MotionPlannerOptions& options);

// Plans a collision-free path. The world's gripper and held-body poses are restored afterwards.
MotionPlan plan_motion(CollisionWorld& world, const MotionQuery& query,
                       const MotionPlannerOptions& options, uint64_t seed);

}  // namespace rpn::envs::kitchen
