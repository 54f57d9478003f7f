#pragma once
// Drawing a grid instance (task draw + layout) from one seed (docs/decisions.md G-14, G-15, G-1,
// G-3). The draws come from one rpn::Rng(seed) in the reference's order of sampling steps:
//   DoorKey:  task colours (D distinct, random order), D lock coins; door-cell permutation; per
//             door in entity order its distractor state then its cell; keys in entity order
//             (rejection on [2..9]^2); agent (any empty cell, uniform direction).
//   RoomGoal: [train mix: the k-d / d-g coin]; room permutation of the colours; target index;
//             per colour in entity order: door lock (non-target doors), key (hallway room j, then
//             rejection in its 5x5 rectangle away from (6, 6)), floor tile (same side room);
//             agent (hallway room j, retried until the front cell is empty or a wall).

#include <cstdint>
#include <optional>
#include <string>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/envs/grid/domains.h"
#include "rpn/envs/grid/world.h"

namespace rpn::envs::grid {

enum class RoomGoalVariant : uint8_t {
  kKeyDoor,      // k-d: Open a locked target door (key, then door)
  kDoorGoal,     // d-g: open the (unlocked, closed) target door, then stand on its tile
  kKeyDoorGoal,  // k-d-g: key, door, tile
  kTrainMix,     // roomgoal-train: k-d or d-g by a fair coin drawn first from the seed (G-2)
};

struct GridTaskOptions {
  Layout layout = Layout::kDoorKey;
  // DoorKey: number of task doors D, in [1, 6].
  int num_doors = 2;
  // RoomGoal: which task.
  RoomGoalVariant variant = RoomGoalVariant::kKeyDoor;
  // G-1 default (false): distractor door states are re-drawn every episode. true: the reference's
  // accidental freeze, bug-compatible: DoorKey distractors are a fixed function of the set of task
  // colours, RoomGoal non-target locks a fixed function of (room map, target) (docs G-3).
  bool freeze_distractors = false;

  Status validate() const;
};

// Where the reference puts things (exposed for tests).
inline constexpr int kDoorKeySize = 11;
inline constexpr int kRoomGoalSize = 13;
// DoorKey door cells (G-14), in the reference's list order.
inline constexpr int kDoorKeyDoorCells[6][2] = {{1, 5}, {9, 5}, {3, 1}, {7, 1}, {3, 9}, {7, 9}};
// RoomGoal side rooms 0..5 = (col, row) (0,0) (0,1) (0,2) (2,0) (2,1) (2,2): door cells.
inline constexpr int kRoomGoalDoorCells[6][2] = {{4, 2}, {4, 6}, {4, 10}, {8, 2}, {8, 6}, {8, 10}};

struct Instance {
  GridWorld world;
  Problem problem;
  // The resolved RoomGoal task (never kTrainMix); kKeyDoor for DoorKey.
  RoomGoalVariant variant = RoomGoalVariant::kKeyDoor;
  // RoomGoal: the task colour (0..5, task order) of each side room, and the target colour.
  int room_colour[6] = {0, 1, 2, 3, 4, 5};
  int target_colour = -1;
  // DoorKey: the task colours in goal order.
  std::vector<int> task_colours;
};

// Precondition: options.validate() is ok. `task_seed` set: the task draw (DoorKey colours and lock
// coins; RoomGoal mix coin, room permutation and target) comes from Rng(*task_seed) instead of the
// layout's stream, so instances of one task seed share the task and differ in layout (the
// reference's tasks x episodes structure, docs/decisions.md A-2); the layout draws keep their
// order. Unset: everything from Rng(seed), as before.
Instance sample_instance(const GridTaskOptions& options, uint64_t seed,
                         std::optional<uint64_t> task_seed = std::nullopt);

// The empty walls of each layout (RoomGoal: 3 x 3 rooms, hallway walls removed), no objects,
// agent at the reference's start (1,1)/(6,6) facing east. For hand-made test states.
GridWorld empty_world(Layout layout);

}  // namespace rpn::envs::grid
