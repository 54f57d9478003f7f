#pragma once
// Hand-made grid states for tests: every object of the domain exists but starts "missing" (off
// the grid, in no hand); a test places the ones it needs.

#include "rpn/envs/grid/domains.h"
#include "rpn/envs/grid/instance.h"
#include "rpn/envs/grid/world.h"

namespace rpn::envs::grid::testing {

inline GridWorld blank_world(Layout layout) {
  GridWorld w = empty_world(layout);
  for (int t = 0; t < kNumColours; ++t) {
    const uint8_t colour = kTaskColourIndex[static_cast<size_t>(t)];
    GridObject door{kTypeDoor, colour};
    door.missing = true;
    GridObject key{kTypeKey, colour};
    key.missing = true;
    w.add_object(door);
    w.add_object(key);
    if (layout == Layout::kRoomGoal) {
      GridObject tile{kTypeFloor, colour};
      tile.missing = true;
      w.add_object(tile);
    }
  }
  return w;
}

// Task colour indices (entity order).
inline constexpr int kRed = 0, kGreen = 1, kBlue = 2, kYellow = 3, kPurple = 4, kGrey = 5;

inline void put_door(GridWorld& w, Layout l, int t, int x, int y, bool open, bool locked) {
  const int i = door_object(l, t);
  w.set_wall(x, y, false);  // RoomGoal doors replace a wall cell
  w.place_object(i, x, y);
  w.mutable_object(i).is_open = open;
  w.mutable_object(i).is_locked = locked;
}

inline void put_key(GridWorld& w, Layout l, int t, int x, int y) {
  w.place_object(key_object(l, t), x, y);
}

// A blank DoorKey world with the locked door of colour t at (door_x, door_y), its key at
// (key_x, key_y) and the agent at (5, 5) facing east.
inline GridWorld locked_door_world(int t, int door_x, int door_y, int key_x, int key_y) {
  GridWorld w = blank_world(Layout::kDoorKey);
  put_door(w, Layout::kDoorKey, t, door_x, door_y, false, true);
  put_key(w, Layout::kDoorKey, t, key_x, key_y);
  w.set_agent(5, 5, 0);
  return w;
}

}  // namespace rpn::envs::grid::testing
