// Controllers (docs/decisions.md G-4, G-5, G-17): A* over poses is optimal (against BFS) on random
// layouts and its plans really reach the target; goto facing / on; every Bad Goal case of G-17 and
// G-7; Controller failure when boxed in; the open-door goal and its leniencies.

#include "rpn/envs/grid/controller.h"

#include <gtest/gtest.h>

#include <queue>

#include "envs/grid/grid_test_util.h"
#include "rpn/envs/grid/domains.h"
#include "rpn/envs/grid/instance.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::grid {
namespace {

using namespace testing;  // NOLINT
constexpr Layout kDK = Layout::kDoorKey;
constexpr Layout kRG = Layout::kRoomGoal;

// BFS over poses with the same moves: distance from the agent's pose to every pose.
std::vector<int> bfs_poses(const GridWorld& w) {
  const int h4 = w.height() * 4;
  std::vector<int> dist(static_cast<size_t>(w.width() * h4), -1);
  std::queue<int> q;
  const int s = w.agent_x() * h4 + w.agent_y() * 4 + w.agent_dir();
  dist[static_cast<size_t>(s)] = 0;
  q.push(s);
  while (!q.empty()) {
    const int p = q.front();
    q.pop();
    const int x = p / h4, y = (p / 4) % w.height(), d = p % 4;
    int next[3] = {-1, x * h4 + y * 4 + (d + 1) % 4, x * h4 + y * 4 + (d + 3) % 4};
    const int fx = x + kDirDx[d], fy = y + kDirDy[d];
    if (w.can_stand(fx, fy)) next[0] = fx * h4 + fy * 4 + d;
    for (int n : next) {
      if (n < 0 || dist[static_cast<size_t>(n)] >= 0) continue;
      dist[static_cast<size_t>(n)] = dist[static_cast<size_t>(p)] + 1;
      q.push(n);
    }
  }
  return dist;
}

void check_optimal_on(const GridTaskOptions& opt, int seeds) {
  PosePlanner planner;
  std::vector<int> actions;
  int reachable = 0, unreachable = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    const Instance inst = sample_instance(opt, static_cast<uint64_t>(seed));
    const GridWorld& w = inst.world;
    const auto dist = bfs_poses(w);
    const int h4 = w.height() * 4;
    for (int x = 0; x < w.width(); ++x) {
      for (int y = 0; y < w.height(); ++y) {
        for (int d = 0; d < 4; ++d) {
          const int want = w.can_stand(x, y) ? dist[static_cast<size_t>(x * h4 + y * 4 + d)] : -1;
          const bool ok = planner.plan_to(w, {x, y, d}, &actions);
          ASSERT_EQ(ok, want >= 0) << "seed " << seed << " pose " << x << "," << y << "," << d;
          if (!ok) {
            ++unreachable;
            continue;
          }
          ++reachable;
          ASSERT_EQ(static_cast<int>(actions.size()), want);
          // Executing the plan reaches the pose.
          GridWorld copy = w;
          for (int a : actions) copy.step(a);
          ASSERT_EQ(copy.agent_x(), x);
          ASSERT_EQ(copy.agent_y(), y);
          ASSERT_EQ(copy.agent_dir(), d);
        }
      }
    }
  }
  EXPECT_GT(reachable, 0);
  EXPECT_GT(unreachable, 0);
}

TEST(PosePlanner, OptimalAgainstBfsDoorKey) {
  GridTaskOptions opt;
  opt.num_doors = 2;
  check_optimal_on(opt, 25);
}

TEST(PosePlanner, OptimalAgainstBfsRoomGoal) {
  GridTaskOptions opt;
  opt.layout = kRG;
  opt.variant = RoomGoalVariant::kKeyDoorGoal;
  check_optimal_on(opt, 25);
}

TEST(PosePlanner, TieBreakPinned) {
  // From (2, 2) facing east to (4, 4) facing east: several 6-action plans exist (F F R F F L,
  // F R F L F ..., R F F L F F, ...). The successor order forward, right, left with the FIFO
  // open-list tie-break (docs/decisions.md G-4) picks one of them; pinned.
  GridWorld w = blank_world(kDK);
  w.set_agent(2, 2, 0);
  PosePlanner planner;
  std::vector<int> actions;
  ASSERT_TRUE(planner.plan_to(w, {4, 4, 0}, &actions));
  EXPECT_EQ(actions, (std::vector<int>{kForward, kRight, kForward, kForward, kLeft, kForward}));
  // The unique 5-action plan to (4, 4) facing south.
  ASSERT_TRUE(planner.plan_to(w, {4, 4, 1}, &actions));
  EXPECT_EQ(actions, (std::vector<int>{kForward, kForward, kRight, kForward, kForward}));
}

TEST(PosePlanner, GotoFacingCandidatesAndTies) {
  GridWorld w = blank_world(kDK);
  put_key(w, kDK, kRed, 5, 5);
  PosePlanner planner;
  std::vector<int> actions;
  // Already facing it from the west: empty plan.
  w.set_agent(4, 5, 0);
  ASSERT_TRUE(planner.goto_cell(w, 5, 5, GotoMode::kFacing, &actions));
  EXPECT_TRUE(actions.empty());
  // From (5, 3) facing south: the north neighbour (5, 4) facing south is one step.
  w.set_agent(5, 3, 1);
  ASSERT_TRUE(planner.goto_cell(w, 5, 5, GotoMode::kFacing, &actions));
  EXPECT_EQ(actions, (std::vector<int>{kForward}));
  // Equidistant candidates: east (6,5) facing west and south (5,6) facing north from (6,6)
  // facing north / west... from (6, 6) facing west, east-candidate needs right + forward... the
  // east neighbour comes first in the order, so it wins ties.
  w.set_agent(6, 6, 3);  // facing north: forward reaches (6,5) facing north, then left = 2
  ASSERT_TRUE(planner.goto_cell(w, 5, 5, GotoMode::kFacing, &actions));
  EXPECT_EQ(actions, (std::vector<int>{kForward, kLeft}));
  // On mode: stand on the cell itself.
  put_door(w, kDK, kBlue, 3, 1, true, false);
  w.set_agent(3, 3, 3);
  ASSERT_TRUE(planner.goto_cell(w, 3, 1, GotoMode::kOn, &actions));
  EXPECT_EQ(actions, (std::vector<int>{kForward, kForward}));
}

symbolic::Goal goal(const symbolic::Domain& d, const char* text) {
  auto g = symbolic::parse_goal(d, text);
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
  return g.ok() ? *g : symbolic::Goal{};
}

MacroStatus status_of(const GridWorld& w, const symbolic::Domain& d, const char* text) {
  PosePlanner planner;
  return plan_macro(w, d, goal(d, text), planner).status;
}

TEST(Macro, BadGoalCases) {
  const auto& d = *roomgoal_domain();
  GridWorld w = blank_world(kRG);
  put_door(w, kRG, kRed, 4, 2, true, false);     // open
  put_door(w, kRG, kGreen, 4, 6, false, true);   // locked
  put_door(w, kRG, kBlue, 4, 10, false, false);  // closed
  put_key(w, kRG, kGreen, 6, 2);
  put_key(w, kRG, kBlue, 6, 10);
  w.place_object(floor_object(kRed), 2, 2);
  w.set_agent(6, 5, 3);
  // Expects `status` for each goal text.
  auto expect_status = [&](MacroStatus status, std::initializer_list<const char*> goals) {
    for (const char* g : goals) EXPECT_EQ(status_of(w, d, g), status) << g;
  };
  // G-7: a Missing atom, or any atom on a missing object (key_red was never placed).
  expect_status(MacroStatus::kBadGoal, {"Missing(key_blue)", "Holding(key_red)"});
  // Check 2: Open(True) / Locked(False) need a door that is not open.
  expect_status(MacroStatus::kBadGoal,
                {"Open(door_red)", "Open(key_green)", "!Locked(door_red) & Open(door_red)"});
  // Check 4: On needs something that can be stood on; an open door is fine.
  expect_status(MacroStatus::kBadGoal, {"On(door_blue)", "On(key_green)"});
  expect_status(MacroStatus::kOk, {"On(door_red)"});
  // Check 3: Holding needs a key.
  expect_status(MacroStatus::kBadGoal, {"Holding(door_blue)"});
  // No recognised form: Locked(True), Holding(False), lone !Locked, On(False), two atoms.
  expect_status(MacroStatus::kBadGoal,
                {"Locked(door_blue)", "!Holding(key_green)", "!Locked(door_blue)", "!On(floor_red)",
                 "Open(door_blue) & Holding(key_green)", "Open(door_blue) & !Locked(door_green)"});
  PosePlanner planner;
  EXPECT_EQ(plan_macro(w, d, symbolic::Goal{}, planner).status, MacroStatus::kBadGoal);
  // Holding while the hand is full (even the key already held) is Bad Goal.
  w.set_agent(6, 3, 3);
  w.step(kPickup);
  ASSERT_EQ(w.carrying(), key_object(kRG, kGreen));
  expect_status(MacroStatus::kBadGoal, {"Holding(key_green)", "Holding(key_blue)"});
  // Acceptable forms ("!Open(door_red)" toggles it shut).
  expect_status(MacroStatus::kOk, {"Open(door_blue)", "Open(door_green) & !Locked(door_green)",
                                   "!Open(door_red)", "On(floor_red)"});
}

TEST(Macro, ControllerFailureWhenBoxedIn) {
  const auto& d = *doorkey_domain();
  GridWorld w = blank_world(kDK);
  // Agent at (5, 5) boxed in by four keys; the target key_grey sits elsewhere.
  put_key(w, kDK, kRed, 6, 5);
  put_key(w, kDK, kGreen, 4, 5);
  put_key(w, kDK, kBlue, 5, 4);
  put_key(w, kDK, kYellow, 5, 6);
  put_key(w, kDK, kGrey, 8, 8);
  put_door(w, kDK, kRed, 1, 5, false, false);
  w.set_agent(5, 5, 0);
  PosePlanner planner;
  EXPECT_EQ(plan_macro(w, d, goal(d, "Holding(key_grey)"), planner).status,
            MacroStatus::kControllerFailure);
  EXPECT_EQ(plan_macro(w, d, goal(d, "Open(door_red)"), planner).status,
            MacroStatus::kControllerFailure);
  // But the adjacent keys are reachable: facing red key east already -> just pickup.
  const MacroPlan p = plan_macro(w, d, goal(d, "Holding(key_red)"), planner);
  EXPECT_EQ(p.status, MacroStatus::kOk);
  EXPECT_EQ(p.actions, (std::vector<int>{kPickup}));
}

TEST(Macro, ControllersNeverOpenDoors) {
  // RoomGoal: a closed door between the agent and the tile is a Controller failure.
  const auto& d = *roomgoal_domain();
  GridWorld w = blank_world(kRG);
  put_door(w, kRG, kRed, 4, 2, false, false);
  w.place_object(floor_object(kRed), 2, 2);
  w.set_agent(6, 6, 0);
  PosePlanner planner;
  EXPECT_EQ(plan_macro(w, d, goal(d, "On(floor_red)"), planner).status,
            MacroStatus::kControllerFailure);
  w.mutable_object(door_object(kRG, kRed)).is_open = true;
  const MacroPlan p = plan_macro(w, d, goal(d, "On(floor_red)"), planner);
  ASSERT_EQ(p.status, MacroStatus::kOk);
  GridWorld copy = w;
  for (int a : p.actions) copy.step(a);
  EXPECT_EQ(copy.agent_x(), 2);
  EXPECT_EQ(copy.agent_y(), 2);
  // Already on it: empty plan.
  const MacroPlan again = plan_macro(copy, d, goal(d, "On(floor_red)"), planner);
  EXPECT_EQ(again.status, MacroStatus::kOk);
  EXPECT_TRUE(again.actions.empty());
}

TEST(Macro, KeyDoorSequence) {
  const auto& d = *doorkey_domain();
  GridWorld w = locked_door_world(kBlue, 9, 5, 3, 7);
  PosePlanner planner;
  // Opening a locked door without its key: goto + toggle, a silent no-op (7.3 consequence).
  MacroPlan p = plan_macro(w, d, goal(d, "Open(door_blue) & !Locked(door_blue)"), planner);
  ASSERT_EQ(p.status, MacroStatus::kOk);
  EXPECT_EQ(p.actions.back(), kToggle);
  p = plan_macro(w, d, goal(d, "Holding(key_blue)"), planner);
  ASSERT_EQ(p.status, MacroStatus::kOk);
  EXPECT_EQ(p.actions.back(), kPickup);
  for (int a : p.actions) w.step(a);
  ASSERT_EQ(w.carrying(), key_object(kDK, kBlue));
  p = plan_macro(w, d, goal(d, "Open(door_blue) & !Locked(door_blue)"), planner);
  ASSERT_EQ(p.status, MacroStatus::kOk);
  for (int a : p.actions) w.step(a);
  EXPECT_TRUE(w.object(door_object(kDK, kBlue)).is_open);
  EXPECT_TRUE(w.object(key_object(kDK, kBlue)).missing);
  // The used key: any atom on it is Bad Goal now.
  EXPECT_EQ(plan_macro(w, d, goal(d, "Holding(key_blue)"), planner).status, MacroStatus::kBadGoal);
}

}  // namespace
}  // namespace rpn::envs::grid
