#pragma once
// The kitchen's collision world (docs/decisions.md K-19): every body and the floating gripper as
// Bullet collision objects in a plain btCollisionWorld, with poses, AABBs and contact tests. Bullet
// stays behind the PIMPL; callers use ObjectId handles and plain geometry.

#include <array>
#include <memory>
#include <span>

#include "rpn/envs/kitchen/geometry.h"
#include "rpn/envs/kitchen/objects.h"

namespace rpn::envs::kitchen {

// The floating gripper's collision geometry, in the end-effector frame (origin at the grasp point,
// z up while grasping from the top): a palm box above the grasp point and two fingers.
struct GripperGeometry {
  static constexpr double kPalmWidth = 0.06;   // m, along x
  static constexpr double kPalmDepth = 0.075;  // m, along y
  static constexpr double kPalmHeight = 0.04;  // m
  static constexpr double kClearance = 0.004;  // m between the grasp point and the palm bottom
};

class CollisionWorld {
 public:
  CollisionWorld();  // builds all 18 bodies (build_model) and the gripper
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  void set_pose(ObjectId o, const Pose& pose);
  const Pose& pose(ObjectId o) const;
  // World AABB from Bullet (margins included).
  Aabb aabb(ObjectId o) const;
  // The AABB the body would have at `pose` (the pose is not changed).
  Aabb aabb_at(ObjectId o, const Pose& pose) const;

  // Contact test (distance <= 0, margins included) between two bodies.
  bool in_collision(ObjectId a, ObjectId b) const;
  // True when `o` touches any body other than itself and those in `ignore`.
  bool collides_with_any(ObjectId o, std::span<const ObjectId> ignore) const;

  // The gripper's end-effector pose (its yaw rotates the palm).
  void set_gripper(const Pose& ee);
  const Pose& gripper() const;
  bool gripper_collides_with_any(std::span<const ObjectId> ignore) const;

  // The model each body was built from (the renderer draws the same parts).
  const ObjectModel& model(ObjectId o) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rpn::envs::kitchen
