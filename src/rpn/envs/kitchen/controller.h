#pragma once
// The kitchen's low-level controller: one subgoal of one or two atoms with exactly one On or
// Activated atom becomes a pick-and-place or an activate macro of the floating gripper, with
// grasp, placement and hover checks and, unless teleporting, planned motions (docs/decisions.md
// K-5..K-8, K-14..K-17). It moves bodies in the collision world and updates the state.

#include <cstdint>
#include <string_view>

#include "rpn/base/rng.h"
#include "rpn/envs/env.h"
#include "rpn/envs/kitchen/collision_world.h"
#include "rpn/envs/kitchen/motion.h"
#include "rpn/envs/kitchen/state.h"
#include "rpn/symbolic/goal.h"

namespace rpn::envs::kitchen {

// noop 0, pick 1, place 2, activate 3; noop is the end-of-sequence action.
inline constexpr int kNoop = 0, kPick = 1, kPlace = 2, kActivate = 3;

struct ControllerOptions {
  // Skip motion planning: grasp and placement poses are still collision-checked, paths are not.
  bool teleport = false;
  MotionPlannerOptions planner;
  int placement_rounds = 100;  // rounds of 10 rings x 10 samples per place (K-14)
  int planned_placements = 5;  // placement candidates tried with motion planning per place
  // A broken support relation after an action fails the macro as a controller failure.
  bool fail_on_integrity = true;
};

// The random streams of one episode's motions and placements: query k of an episode draws from
// derive_seed(scene seed, stream, k), so an episode's motions do not depend on earlier ones.
struct MotionStreams {
  uint64_t scene_seed = 0;
  int queries = 0;
  uint64_t next(std::string_view stream) {
    return derive_seed(scene_seed, stream, static_cast<uint64_t>(queries++));
  }
};

// Runs the macro for `subgoal` (Bad Goal when it has no macro, a controller failure when the
// macro cannot be executed, with the reason in `detail`); `before_action` is called with each
// primitive action's index before it changes the scene.
MacroOutcome execute_macro(const ControllerOptions& options, const symbolic::Goal& subgoal,
                           const BeforeActionHook& before_action, CollisionWorld& world,
                           KitchenState& state, MotionStreams& streams);

}  // namespace rpn::envs::kitchen
