// Instance sampling (docs/decisions.md G-14, G-15, G-1): placement constraints, distractor
// frequencies, the RoomGoal layout rules, problems per G-15, and a pinned determinism hash.

#include "rpn/envs/grid/instance.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>

#include "rpn/base/hash.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::grid {
namespace {

constexpr Layout kDK = Layout::kDoorKey;
constexpr Layout kRG = Layout::kRoomGoal;

GridTaskOptions doorkey(int d) {
  GridTaskOptions o;
  o.num_doors = d;
  return o;
}
GridTaskOptions roomgoal(RoomGoalVariant v) {
  GridTaskOptions o;
  o.layout = kRG;
  o.variant = v;
  return o;
}

TEST(DoorKeyInstance, PlacementConstraints) {
  std::set<std::pair<int, int>> door_cells;
  for (const auto& c : kDoorKeyDoorCells) door_cells.insert({c[0], c[1]});
  int key_in_row9 = 0;
  for (int d = 1; d <= 6; ++d) {
    for (uint64_t seed = 0; seed < 300; ++seed) {
      const Instance inst = sample_instance(doorkey(d), seed);
      const GridWorld& w = inst.world;
      ASSERT_EQ(w.num_objects(), 12);
      std::set<std::pair<int, int>> used;
      for (int t = 0; t < 6; ++t) {
        const GridObject& door = w.object(door_object(kDK, t));
        const GridObject& key = w.object(key_object(kDK, t));
        ASSERT_EQ(door.type, kTypeDoor);
        ASSERT_EQ(key.type, kTypeKey);
        ASSERT_EQ(door.colour, kTaskColourIndex[static_cast<size_t>(t)]);
        EXPECT_TRUE(door_cells.count({door.x, door.y}));
        used.insert({door.x, door.y});
        EXPECT_FALSE(door.is_open && door.is_locked);
        // Keys: [2..9]^2, never on a door.
        EXPECT_GE(key.x, 2);
        EXPECT_LE(key.x, 9);
        EXPECT_GE(key.y, 2);
        EXPECT_LE(key.y, 9);
        key_in_row9 += key.y == 9;
      }
      EXPECT_EQ(used.size(), 6u);
      // Task doors are closed.
      for (int c : inst.task_colours) EXPECT_FALSE(w.object(door_object(kDK, c)).is_open);
      ASSERT_EQ(static_cast<int>(inst.task_colours.size()), d);
      EXPECT_EQ(std::set<int>(inst.task_colours.begin(), inst.task_colours.end()).size(),
                static_cast<size_t>(d));
      // Agent on an empty interior cell.
      EXPECT_TRUE(w.is_empty(w.agent_x(), w.agent_y()));
    }
  }
  EXPECT_GT(key_in_row9, 0);
}

TEST(DoorKeyInstance, DistractorAndLockFrequencies) {
  // G-1: distractors 1/2 locked, 1/4 open, 1/4 closed, re-drawn per episode; task locks 1/2.
  int locked = 0, open = 0, closed = 0, task_locked = 0, task_doors = 0;
  int colour_first[6] = {};
  const int n = 4000;
  for (uint64_t seed = 0; seed < n; ++seed) {
    const Instance inst = sample_instance(doorkey(2), seed);
    colour_first[inst.task_colours[0]]++;
    for (int t = 0; t < 6; ++t) {
      const GridObject& door = inst.world.object(door_object(kDK, t));
      const bool is_task = t == inst.task_colours[0] || t == inst.task_colours[1];
      if (is_task) {
        ++task_doors;
        task_locked += door.is_locked;
        continue;
      }
      locked += door.is_locked;
      open += door.is_open;
      closed += !door.is_locked && !door.is_open;
    }
  }
  const double total = 4.0 * n;  // 16000 distractors: sd of a 1/2 share ~ 0.004
  EXPECT_NEAR(locked / total, 0.5, 0.02);
  EXPECT_NEAR(open / total, 0.25, 0.02);
  EXPECT_NEAR(closed / total, 0.25, 0.02);
  EXPECT_NEAR(static_cast<double>(task_locked) / task_doors, 0.5, 0.02);
  for (int c : colour_first) EXPECT_NEAR(c / static_cast<double>(n), 1.0 / 6, 0.03);
}

TEST(DoorKeyInstance, FrozenDistractorsDependOnTheColourSetOnly) {
  GridTaskOptions o = doorkey(2);
  o.freeze_distractors = true;
  std::map<uint64_t, std::vector<int>> seen;  // colour set -> distractor states
  int sets_checked = 0;
  for (uint64_t seed = 0; seed < 400; ++seed) {
    const Instance inst = sample_instance(o, seed);
    uint64_t set = 0;
    for (int c : inst.task_colours) set |= uint64_t{1} << c;
    std::vector<int> states;
    for (int t = 0; t < 6; ++t) {
      if (set >> t & 1) continue;
      const GridObject& door = inst.world.object(door_object(kDK, t));
      states.push_back(door.is_locked ? 2 : (door.is_open ? 0 : 1));
    }
    auto [it, fresh] = seen.emplace(set, states);
    if (!fresh) {
      EXPECT_EQ(it->second, states);
      ++sets_checked;
    }
  }
  EXPECT_EQ(seen.size(), 15u);
  EXPECT_GT(sets_checked, 300);
}

TEST(DoorKeyInstance, ProblemPerSpec) {
  // 4.1: goal = Open per task colour in order; locked -> [Holding(key)], [Open, !Locked] and both
  // dependency pairs; unlocked -> [Open]; last step = goal.
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Instance inst = sample_instance(doorkey(3), seed);
    const Problem& p = inst.problem;
    ASSERT_EQ(p.goal.size(), 3u);
    size_t k = 0, deps = 0;
    for (size_t i = 0; i < 3; ++i) {
      const int c = inst.task_colours[i];
      EXPECT_EQ(p.goal[i], (symbolic::Atom{door_object(kDK, c), kOpen, true}));
      if (inst.world.object(door_object(kDK, c)).is_locked) {
        EXPECT_EQ(p.steps[k++],
                  (std::vector<symbolic::Atom>{{key_object(kDK, c), kHolding, true}}));
        EXPECT_EQ(p.steps[k++],
                  (std::vector<symbolic::Atom>{{door_object(kDK, c), kOpen, true},
                                               {door_object(kDK, c), kLocked, false}}));
        deps += 2;
      } else {
        EXPECT_EQ(p.steps[k++], (std::vector<symbolic::Atom>{{door_object(kDK, c), kOpen, true}}));
      }
    }
    EXPECT_EQ(p.steps[k++], p.goal);
    EXPECT_EQ(k, p.steps.size());
    EXPECT_EQ(p.dependencies.size(), deps);
  }
}

TEST(RoomGoalInstance, LayoutConstraints) {
  int key_rows[13] = {};
  int locked_other = 0, other = 0;
  for (auto v :
       {RoomGoalVariant::kKeyDoor, RoomGoalVariant::kDoorGoal, RoomGoalVariant::kKeyDoorGoal}) {
    for (uint64_t seed = 0; seed < 1500; ++seed) {
      const Instance inst = sample_instance(roomgoal(v), seed);
      const GridWorld& w = inst.world;
      ASSERT_EQ(w.num_objects(), 18);
      // Hallway: x in [5, 7], y in [1, 11], no walls (rows 4 and 8 removed).
      for (int x = 5; x <= 7; ++x) {
        for (int y = 1; y <= 11; ++y) EXPECT_FALSE(w.cell(x, y).wall) << x << "," << y;
        EXPECT_TRUE(w.cell(x, 0).wall);
        EXPECT_TRUE(w.cell(x, 12).wall);
      }
      for (int room = 0; room < 6; ++room) {
        const int t = inst.room_colour[room];
        const GridObject& door = w.object(door_object(kRG, t));
        const GridObject& key = w.object(key_object(kRG, t));
        const GridObject& tile = w.object(floor_object(t));
        // The door sits in the middle of the side room's hallway wall, closed.
        EXPECT_EQ(door.x, kRoomGoalDoorCells[room][0]);
        EXPECT_EQ(door.y, kRoomGoalDoorCells[room][1]);
        EXPECT_EQ(door.y % 4, 2);
        EXPECT_FALSE(door.is_open);
        // The tile lies inside the same side room.
        EXPECT_EQ(tile.x < 4, room < 3);
        EXPECT_EQ((tile.y - 1) / 4, room % 3);
        EXPECT_NE(tile.x % 4, 0);
        EXPECT_NE(tile.y % 4, 0);
        // Keys in the hallway, never in row 6, nor on (6, 5) / (6, 7).
        EXPECT_GE(key.x, 5);
        EXPECT_LE(key.x, 7);
        EXPECT_NE(key.y, 6);
        EXPECT_GE(std::abs(key.x - 6) + std::abs(key.y - 6), 2);
        key_rows[key.y]++;
        if (t == inst.target_colour) {
          EXPECT_EQ(door.is_locked, v != RoomGoalVariant::kDoorGoal);  // G-15
        } else {
          ++other;
          locked_other += door.is_locked;
        }
      }
      // The agent is in the hallway and never faces a key or a door.
      EXPECT_GE(w.agent_x(), 5);
      EXPECT_LE(w.agent_x(), 7);
      EXPECT_TRUE(w.is_empty(w.agent_x(), w.agent_y()));
      const int fx = w.front_x(), fy = w.front_y();
      EXPECT_TRUE(w.cell(fx, fy).wall || w.is_empty(fx, fy));
    }
  }
  EXPECT_EQ(key_rows[6], 0);
  EXPECT_NEAR(static_cast<double>(locked_other) / other, 0.5, 0.02);
  // The shared rows 4 and 8 are drawn about twice as often as a plain row (e.g. 2).
  EXPECT_GT(key_rows[4], 1.5 * key_rows[2]);
  EXPECT_GT(key_rows[8], 1.5 * key_rows[10]);
}

TEST(RoomGoalInstance, ProblemsPerVariant) {
  const auto& d = *roomgoal_domain();
  const auto text = [&](const std::vector<symbolic::Atom>& atoms) {
    std::string s;
    for (const auto& a : atoms) s += (s.empty() ? "" : " ; ") + symbolic::format_atom(d, a);
    return s;
  };
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Instance kd = sample_instance(roomgoal(RoomGoalVariant::kKeyDoor), seed);
    const std::string c(kTaskColourName[static_cast<size_t>(kd.target_colour)]);
    ASSERT_EQ(kd.problem.steps.size(), 3u);
    EXPECT_EQ(text(kd.problem.goal), "Open(door_" + c + ")");
    EXPECT_EQ(text(kd.problem.steps[0]), "Holding(key_" + c + ")");
    EXPECT_EQ(text(kd.problem.steps[1]), "Open(door_" + c + ") ; !Locked(door_" + c + ")");
    EXPECT_EQ(kd.problem.dependencies.size(), 2u);
    const Instance dg = sample_instance(roomgoal(RoomGoalVariant::kDoorGoal), seed);
    const std::string c2(kTaskColourName[static_cast<size_t>(dg.target_colour)]);
    ASSERT_EQ(dg.problem.steps.size(), 3u);
    EXPECT_EQ(text(dg.problem.steps[0]), "Open(door_" + c2 + ")");
    EXPECT_EQ(text(dg.problem.steps[1]), "On(floor_" + c2 + ")");
    EXPECT_EQ(text(dg.problem.steps[2]), "On(floor_" + c2 + ")");
    EXPECT_TRUE(dg.problem.dependencies.empty());
    const Instance kdg = sample_instance(roomgoal(RoomGoalVariant::kKeyDoorGoal), seed);
    ASSERT_EQ(kdg.problem.steps.size(), 4u);
    EXPECT_EQ(kdg.problem.steps[2], kdg.problem.goal);
    EXPECT_EQ(kdg.problem.steps[3], kdg.problem.goal);
  }
}

TEST(RoomGoalInstance, TrainMixIsAFairCoin) {
  int dg = 0;
  const int n = 2000;
  for (uint64_t seed = 0; seed < n; ++seed) {
    const Instance inst = sample_instance(roomgoal(RoomGoalVariant::kTrainMix), seed);
    ASSERT_NE(inst.variant, RoomGoalVariant::kTrainMix);
    ASSERT_NE(inst.variant, RoomGoalVariant::kKeyDoorGoal);
    dg += inst.variant == RoomGoalVariant::kDoorGoal;
  }
  EXPECT_NEAR(dg / static_cast<double>(n), 0.5, 0.04);
}

uint64_t layout_hash(const GridTaskOptions& o, uint64_t first, uint64_t count) {
  Hasher h;
  for (uint64_t s = first; s < first + count; ++s) h.add(sample_instance(o, s).world.hash());
  return h.digest();
}

TEST(GridInstance, DeterminismPinned) {
  // Same seed, same instance; the hashes are pinned so that a change of the sampling order or of
  // a distribution shows up (update them deliberately, with a docs/decisions.md note).
  EXPECT_EQ(sample_instance(doorkey(2), 7).world.hash(),
            sample_instance(doorkey(2), 7).world.hash());
  EXPECT_NE(sample_instance(doorkey(2), 7).world.hash(),
            sample_instance(doorkey(2), 8).world.hash());
  EXPECT_EQ(layout_hash(doorkey(2), 0, 5), 4381216722010485876u);
  EXPECT_EQ(layout_hash(doorkey(6), 0, 5), 12634364035389457451u);
  EXPECT_EQ(layout_hash(roomgoal(RoomGoalVariant::kKeyDoorGoal), 0, 5), 16163022147612247524u);
  EXPECT_EQ(layout_hash(roomgoal(RoomGoalVariant::kTrainMix), 0, 5), 4034327192747855465u);
}

// Tasks x episodes (docs/decisions.md A-2): a task seed fixes the task draw (colours, lock coins)
// and nothing else; without one every seed draws its own task, as before.
TEST(DoorKeyInstance, TaskSeedFixesTheTaskNotTheLayout) {
  const GridTaskOptions o = doorkey(3);
  const Instance a = sample_instance(o, 11, uint64_t{99});
  const Instance b = sample_instance(o, 12, uint64_t{99});
  EXPECT_EQ(a.task_colours, b.task_colours);
  EXPECT_EQ(a.problem.steps, b.problem.steps);  // same lock coins: same expert steps
  EXPECT_FALSE(a.world.agent_x() == b.world.agent_x() && a.world.agent_y() == b.world.agent_y() &&
               a.world.object(key_object(kDK, 0)).x == b.world.object(key_object(kDK, 0)).x);
  // No task seed: the seed alone, unchanged by the option's existence.
  const Instance c = sample_instance(o, 11);
  const Instance d = sample_instance(o, 11, std::nullopt);
  EXPECT_EQ(c.task_colours, d.task_colours);
  EXPECT_EQ(c.world.agent_x(), d.world.agent_x());
  // Over many task seeds the task draw keeps its distribution: every colour leads sometimes.
  std::set<int> first;
  for (uint64_t t = 0; t < 200; ++t) first.insert(sample_instance(o, 5, t).task_colours[0]);
  EXPECT_EQ(first.size(), 6u);
}

}  // namespace
}  // namespace rpn::envs::grid
