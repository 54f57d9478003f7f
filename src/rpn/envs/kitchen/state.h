#pragma once
// The kitchen's mutable symbolic state, apart from the fixed scene model (objects.h) and the
// body poses (collision_world.h): the unary flags, the On relation, the held body, the tints the
// renderer shows, and the rules that recompute them from the poses (docs/kitchen-objects.md,
// "Rules").

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "rpn/envs/kitchen/collision_world.h"
#include "rpn/envs/kitchen/geometry.h"
#include "rpn/envs/kitchen/objects.h"
#include "rpn/envs/kitchen/renderer.h"
#include "rpn/symbolic/goal.h"

namespace rpn::envs::kitchen {

// m: on(a, b) holds when a's base is within this of b's AABB top (the support rule).
inline constexpr double kOnTolerance = 0.01;

// on(a, b) by the support rule: a's base (AABB bottom centre) within kOnTolerance of b's AABB
// top, inside b's xy box.
bool on_rule(const Aabb& a, const Aabb& b);

struct KitchenState {
  std::array<bool, kNumObjects> grasped{}, cooked{}, cleaned{}, activated{};
  std::array<BodyLook::Tint, kNumObjects> tint{};
  std::array<std::array<bool, kNumObjects>, kNumObjects> on{};  // on[a][b]
  std::optional<ObjectId> held;
  Pose held_in_ee;  // the held body's pose in the end-effector frame
  // Bumped by every change (update_predicates); keys the rendered frame and crops.
  uint64_t version = 0;

  // Everything but the version back to the start of an episode: nothing held, no flag set.
  void clear();
  // grasped / cooked / cleaned / activated of `o`; `predicate` must be unary.
  bool flag(ObjectId o, int predicate) const;
  // Sets a unary flag with its tint (cooked browns, cleaned lightens an uncooked body); the
  // caller recomputes the predicates.
  void set_flag(ObjectId o, int predicate, bool value);
  // Empty when every body has at most one support; otherwise names the first violation.
  std::string integrity_violation() const;
  // (E x P) cells in the kitchen domain's order.
  symbolic::SymbolicState symbolic() const;
  // One line of facts for body `o` (" on tray grasped cleaned ..."), for text renderings.
  std::string facts(ObjectId o) const;
};

// Recomputes On from the world's AABBs, then cooking on an active stove (cleaned veggies in the
// pot, cleaned fruits in the pan) and cleaning on an active sink, and bumps the version.
void update_predicates(const CollisionWorld& world, KitchenState& state);

}  // namespace rpn::envs::kitchen
