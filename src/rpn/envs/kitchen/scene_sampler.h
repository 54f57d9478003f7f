#pragma once
// Drawing an initial kitchen scene: the fixed bodies (stove, sink, serving areas, tray) at their
// places on the table, then the ingredients and plates on the table and the pot and pan on the
// tray at random collision-free poses, in the reference's order (docs/decisions.md K-4).

#include "rpn/base/rng.h"
#include "rpn/envs/kitchen/collision_world.h"

namespace rpn::envs::kitchen {

// m above the support's AABB top at which placed bodies rest (the support rule's margin).
inline constexpr double kPlaceClearance = 0.001;

// Poses every body of `world` from `rng`, `body_attempts` collision-checked tries per random
// body; false when a body found no free pose (the caller draws the scene again).
bool sample_scene(CollisionWorld& world, int body_attempts, Rng& rng);

}  // namespace rpn::envs::kitchen
