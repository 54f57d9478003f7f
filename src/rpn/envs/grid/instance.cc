#include "rpn/envs/grid/instance.h"

#include <fmt/format.h>

#include <cstdlib>
#include <optional>

#include "rpn/base/check.h"
#include "rpn/base/rng.h"

namespace rpn::envs::grid {

namespace {

using symbolic::Atom;

bool coin(Rng& rng) { return rng.below(2) == 1; }

// Appends the expert steps of one target door (G-15).
void add_door_steps(Layout layout, int t, bool locked, Problem* p) {
  const Atom open{door_object(layout, t), kOpen, true};
  const Atom unlocked{door_object(layout, t), kLocked, false};
  if (locked) {
    p->steps.push_back({Atom{key_object(layout, t), kHolding, true}});
    p->steps.push_back({open, unlocked});
    p->dependencies.push_back({open, unlocked});
    p->dependencies.push_back({unlocked, open});
  } else {
    p->steps.push_back({open});
  }
}

GridObject door(int t, bool locked, bool open) {
  GridObject o;
  o.type = kTypeDoor;
  o.colour = kTaskColourIndex[static_cast<size_t>(t)];
  o.is_locked = locked;
  o.is_open = open && !locked;
  return o;
}

GridObject thing(uint8_t type, int t) {
  GridObject o;
  o.type = type;
  o.colour = kTaskColourIndex[static_cast<size_t>(t)];
  return o;
}

// A distractor door state: locked with p 1/2, else open with p 1/2 (G-1).
void draw_distractor(Rng& rng, bool* locked, bool* open) {
  *locked = coin(rng);
  *open = !*locked && coin(rng);
}

Instance sample_doorkey(const GridTaskOptions& opt, uint64_t seed,
                        std::optional<uint64_t> task_seed) {
  constexpr Layout kL = Layout::kDoorKey;
  Rng rng(seed);
  // The task draw's stream: the layout's own, or its own seed (tasks x episodes, docs A-2).
  Rng task_own(task_seed.value_or(0));
  Rng& task_rng = task_seed ? task_own : rng;
  Instance inst;
  inst.world = empty_world(kL);
  GridWorld& w = inst.world;
  const int d = opt.num_doors;

  // 1. Task draw: D distinct colours in random order, D fair lock coins.
  const std::vector<int> perm = task_rng.permutation(kNumColours);
  inst.task_colours.assign(perm.begin(), perm.begin() + d);
  std::vector<bool> task_locked(static_cast<size_t>(d));
  for (int i = 0; i < d; ++i) task_locked[static_cast<size_t>(i)] = coin(task_rng);

  // Goal, steps, dependencies (G-15).
  Problem& p = inst.problem;
  for (int c : inst.task_colours) p.goal.push_back(Atom{door_object(kL, c), kOpen, true});
  for (int i = 0; i < d; ++i) {
    add_door_steps(kL, inst.task_colours[static_cast<size_t>(i)],
                   task_locked[static_cast<size_t>(i)], &p);
  }
  p.steps.push_back(p.goal);

  // Frozen distractors (bug-compatible option): a function of the unordered colour set only.
  uint64_t colour_set = 0;
  for (int c : inst.task_colours) colour_set |= uint64_t{1} << c;
  Rng frozen(derive_seed(1337, "doorkey-frozen-distractors", colour_set));

  // 2. Door cells: a random permutation of the 6 fixed cells; doors in entity order.
  const std::vector<int> cells = rng.permutation(6);
  for (int t = 0; t < kNumColours; ++t) {
    bool locked = false, open = false;
    int task_index = -1;
    for (int i = 0; i < d; ++i) {
      if (inst.task_colours[static_cast<size_t>(i)] == t) task_index = i;
    }
    if (task_index >= 0) {
      locked = task_locked[static_cast<size_t>(task_index)];
    } else {
      draw_distractor(opt.freeze_distractors ? frozen : rng, &locked, &open);
    }
    GridObject o = door(t, locked, open);
    const int* cell = kDoorKeyDoorCells[cells[static_cast<size_t>(t)]];
    o.x = cell[0];
    o.y = cell[1];
    const int id = w.add_object(o);
    RPN_CHECK(id == door_object(kL, t), "door {} got object index {}", t, id);
    // Keep entity order: reserve the key's slot right after its door (placed below).
    GridObject key = thing(kTypeKey, t);
    key.missing = false;
    w.add_object(key);  // unplaced for now (x = -1)
  }

  // 3. Keys in entity order: uniform over empty cells of [2..9]^2 (rejection, x then y).
  for (int t = 0; t < kNumColours; ++t) {
    for (;;) {
      const int x = static_cast<int>(rng.uniform_int(2, kDoorKeySize));
      const int y = static_cast<int>(rng.uniform_int(2, kDoorKeySize));
      if (!w.is_empty(x, y)) continue;
      w.place_object(key_object(kL, t), x, y);
      break;
    }
  }

  // 4. Agent: any empty cell of the grid, uniform direction.
  for (;;) {
    const int x = static_cast<int>(rng.uniform_int(0, kDoorKeySize));
    const int y = static_cast<int>(rng.uniform_int(0, kDoorKeySize));
    if (!w.is_empty(x, y)) continue;
    w.set_agent(x, y, static_cast<int>(rng.below(4)));
    break;
  }
  return inst;
}

Instance sample_roomgoal(const GridTaskOptions& opt, uint64_t seed,
                         std::optional<uint64_t> task_seed) {
  constexpr Layout kL = Layout::kRoomGoal;
  Rng rng(seed);
  Rng task_own(task_seed.value_or(0));
  Rng& task_rng = task_seed ? task_own : rng;
  Instance inst;
  inst.world = empty_world(kL);
  GridWorld& w = inst.world;

  // 0. The training mix picks k-d or d-g by a fair coin first (G-2).
  RoomGoalVariant variant = opt.variant;
  if (variant == RoomGoalVariant::kTrainMix) {
    variant = coin(task_rng) ? RoomGoalVariant::kDoorGoal : RoomGoalVariant::kKeyDoor;
  }
  inst.variant = variant;
  const bool goal_door_locked = variant != RoomGoalVariant::kDoorGoal;
  const bool do_goal = variant != RoomGoalVariant::kKeyDoor;

  // 1-2. Task draw: side room i gets colour door_colors[i] (door and tile); target index.
  const std::vector<int> door_colours = task_rng.permutation(kNumColours);
  int room_of[kNumColours] = {};
  for (int i = 0; i < 6; ++i) {
    inst.room_colour[i] = door_colours[static_cast<size_t>(i)];
    room_of[door_colours[static_cast<size_t>(i)]] = i;
  }
  const int idx = static_cast<int>(task_rng.below(6));
  const int tc = door_colours[static_cast<size_t>(idx)];
  inst.target_colour = tc;

  // Goal, steps, dependencies (G-15).
  Problem& p = inst.problem;
  const Atom on_tile{floor_object(tc), kOn, true};
  p.goal = {do_goal ? on_tile : Atom{door_object(kL, tc), kOpen, true}};
  add_door_steps(kL, tc, goal_door_locked, &p);
  if (do_goal) p.steps.push_back({on_tile});
  p.steps.push_back(p.goal);

  // Frozen non-target locks (bug-compatible option): a function of (room map, target).
  uint64_t task_key = static_cast<uint64_t>(idx);
  for (int c : door_colours) task_key = task_key * 8 + static_cast<uint64_t>(c);
  Rng frozen(derive_seed(1337, "roomgoal-frozen-locks", task_key));

  // 3. Objects in entity order: door, key, floor of each colour.
  for (int t = 0; t < kNumColours; ++t) {
    const int room = room_of[t];
    // Door: in the middle of the side room's hallway wall, closed; lock per G-15.
    const bool locked = t == tc ? goal_door_locked : coin(opt.freeze_distractors ? frozen : rng);
    GridObject d = door(t, locked, false);
    d.x = kRoomGoalDoorCells[room][0];
    d.y = kRoomGoalDoorCells[room][1];
    w.set_wall(d.x, d.y, false);  // the door replaces its wall cell
    w.add_object(d);
    // Key: hallway room (1, j), then rejection in its 5 x 5 rectangle, away from (6, 6).
    const int j = static_cast<int>(rng.below(3));
    GridObject key = thing(kTypeKey, t);
    bool placed = false;
    for (int tries = 0; tries < 1000 && !placed; ++tries) {
      const int x = static_cast<int>(rng.uniform_int(4, 9));
      const int y = static_cast<int>(rng.uniform_int(4 * j, 4 * j + 5));
      if (!w.is_empty(x, y) || std::abs(x - 6) + std::abs(y - 6) < 2) continue;
      key.x = x;
      key.y = y;
      placed = true;
    }
    RPN_CHECK(placed, "roomgoal: no cell for key {} in hallway room {}", t, j);
    w.add_object(key);
    // Floor tile: uniform over the 9 interior cells of the door's side room.
    const int x0 = room < 3 ? 1 : 9;
    const int y0 = 4 * (room % 3) + 1;
    GridObject tile = thing(kTypeFloor, t);
    tile.x = static_cast<int>(rng.uniform_int(x0, x0 + 3));
    tile.y = static_cast<int>(rng.uniform_int(y0, y0 + 3));
    w.add_object(tile);
  }

  // 4. Agent: hallway room (1, j); uniform empty cell and direction, retried until the cell in
  // front is empty or a wall (never a key or a door).
  const int j = static_cast<int>(rng.below(3));
  for (;;) {
    const int x = static_cast<int>(rng.uniform_int(4, 9));
    const int y = static_cast<int>(rng.uniform_int(4 * j, 4 * j + 5));
    if (!w.is_empty(x, y)) continue;
    const int dir = static_cast<int>(rng.below(4));
    w.set_agent(x, y, dir);
    const int fx = w.front_x(), fy = w.front_y();
    if (w.cell(fx, fy).wall || w.is_empty(fx, fy)) break;
  }
  return inst;
}

}  // namespace

Status GridTaskOptions::validate() const {
  if (layout == Layout::kDoorKey && (num_doors < 1 || num_doors > 6)) {
    return Error{fmt::format("doorkey: num_doors {} outside [1, 6]", num_doors)};
  }
  return ok_status();
}

GridWorld empty_world(Layout layout) {
  if (layout == Layout::kDoorKey) return GridWorld(kDoorKeySize, kDoorKeySize);
  GridWorld w(kRoomGoalSize, kRoomGoalSize);
  // Room walls at x, y in {0, 4, 8, 12}.
  for (int k = 4; k <= 8; k += 4) {
    for (int i = 0; i < kRoomGoalSize; ++i) {
      w.set_wall(k, i, true);
      w.set_wall(i, k, true);
    }
  }
  // Hallway (middle column): the walls between its rooms are removed.
  for (int x = 5; x <= 7; ++x) {
    w.set_wall(x, 4, false);
    w.set_wall(x, 8, false);
  }
  w.set_agent(6, 6, 0);
  return w;
}

Instance sample_instance(const GridTaskOptions& options, uint64_t seed,
                         std::optional<uint64_t> task_seed) {
  RPN_CHECK(options.validate().ok(), "invalid GridTaskOptions: {}",
            options.validate().error().message);
  return options.layout == Layout::kDoorKey ? sample_doorkey(options, seed, task_seed)
                                            : sample_roomgoal(options, seed, task_seed);
}

}  // namespace rpn::envs::grid
