// Labels recorded on the real grid envs: the reference tracer's worked example (D=2, grey unlocked
// then blue locked, 28 actions + done) and label statistics over generated demonstrations
// (docs/decisions.md D-8).

#include <gtest/gtest.h>

#include "rpn/base/rng.h"
#include "rpn/data/recorder.h"
#include "rpn/envs/grid/domains.h"
#include "rpn/envs/grid/grid_env.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/task_registry.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::data {
namespace {

using envs::grid::GridObject;

constexpr int kSatW = 13;
constexpr int kDepW = 24;

std::unique_ptr<envs::Env> make_env(const std::string& task) {
  envs::TaskRegistry reg;
  envs::grid::register_grid_tasks(reg);
  auto env = reg.make(task);
  EXPECT_TRUE(env.ok());
  return std::move(env.value());
}

std::vector<symbolic::Atom> atoms(const symbolic::Domain& d, const std::string& text) {
  return symbolic::parse_goal(d, text)->atoms();
}

// The layout (found by searching doorkey-d2 seeds for the reference run's action counts 13/3/12,
// then written out here so that it does not depend on the instance sampler):
//   agent (9,3) facing west; grey door (3,9) closed, blue door (7,9) locked, key_blue (2,9).
envs::grid::GridWorld worked_example_world() {
  envs::grid::GridWorld w = envs::grid::empty_world(envs::grid::Layout::kDoorKey);
  auto door = [](uint8_t colour, int x, int y, bool open, bool locked) {
    GridObject o;
    o.type = envs::grid::kTypeDoor;
    o.colour = colour;
    o.x = x;
    o.y = y;
    o.is_open = open;
    o.is_locked = locked;
    return o;
  };
  auto key = [](uint8_t colour, int x, int y) {
    GridObject o;
    o.type = envs::grid::kTypeKey;
    o.colour = colour;
    o.x = x;
    o.y = y;
    return o;
  };
  // Entity order red, green, blue, yellow, purple, grey (minigrid colours 0, 1, 2, 4, 3, 5): each
  // colour's door (x, y, open, locked), then its key (x, y).
  struct DoorAndKey {
    uint8_t colour;
    int door_x, door_y;
    bool open, locked;
    int key_x, key_y;
  };
  for (const DoorAndKey& p : std::initializer_list<DoorAndKey>{{0, 3, 1, false, false, 8, 4},
                                                               {1, 7, 1, false, true, 4, 8},
                                                               {2, 7, 9, false, true, 2, 9},
                                                               {4, 9, 5, true, false, 6, 7},
                                                               {3, 1, 5, false, false, 2, 5},
                                                               {5, 3, 9, false, false, 4, 9}}) {
    w.add_object(door(p.colour, p.door_x, p.door_y, p.open, p.locked));
    w.add_object(key(p.colour, p.key_x, p.key_y));
  }
  w.set_agent(9, 3, 2);
  return w;
}

TEST(GridLabels, WorkedExampleGreyThenBlue) {
  auto env = make_env("doorkey-d2");
  auto* grid = dynamic_cast<envs::grid::GridEnv*>(env.get());
  ASSERT_NE(grid, nullptr);
  const auto& d = *env->domain();
  envs::Problem p;
  p.goal = {atoms(d, "Open(door_grey)")[0], atoms(d, "Open(door_blue)")[0]};
  p.steps = {atoms(d, "Open(door_grey)"), atoms(d, "Holding(key_blue)"),
             atoms(d, "Open(door_blue) & !Locked(door_blue)"), p.goal};
  const symbolic::Atom open_b = atoms(d, "Open(door_blue)")[0];
  const symbolic::Atom unl_b = atoms(d, "!Locked(door_blue)")[0];
  p.dependencies = {{open_b, unl_b}, {unl_b, open_b}};
  grid->set_state(worked_example_world(), p);

  const Recording rec = record_expert(*env);
  ASSERT_TRUE(rec.expert.ok()) << rec.expert.reason;
  const auto& steps = rec.episode.steps;
  ASSERT_EQ(steps.size(), 29u);  // 28 actions + done
  EXPECT_EQ(rec.expert.macros, 3);
  EXPECT_EQ(rec.episode.observation_shape, (std::vector<int64_t>{12, 69}));

  for (size_t i = 0; i < steps.size(); ++i) {
    const StepLabels& l = steps[i].labels;
    // Levels: 0-12 L=1 (grey door), 13-15 L=3 (key), 16-27 L=2 (blue door), done L=1.
    const int want_levels = i <= 12 ? 1 : (i <= 15 ? 3 : (i <= 27 ? 2 : 1));
    ASSERT_EQ(l.num_levels, want_levels) << "step " << i;
    EXPECT_EQ(l.reachable.back(), 1);
    for (int k = 0; k + 1 < l.num_levels; ++k) EXPECT_EQ(l.reachable[static_cast<size_t>(k)], 0);
    // Level 0 is [Open(grey)] [Open(blue)] (preimage-index order); its first row is grey.
    ASSERT_GE(l.satisfied.size(), 2u * kSatW);
    EXPECT_EQ(l.satisfied[1], 10);         // entity door_grey
    EXPECT_EQ(l.satisfied[kSatW + 1], 4);  // entity door_blue
    // The top-level grey atom is labelled satisfied from action 13 on.
    EXPECT_EQ(l.satisfied[kSatW - 1], i >= 13 ? 1 : 0) << "step " << i;
    // Blue is satisfied only in the done record (rec_success: the leaf holds in the final state).
    EXPECT_EQ(l.satisfied[2 * kSatW - 1], i == 28 ? 1 : 0) << "step " << i;
    // The two Open atoms: dependency 0 both ways (first two rows, level 0).
    ASSERT_GE(l.dependency.size(), 2u * kDepW);
    EXPECT_EQ(l.dependency[0], 0);
    EXPECT_EQ(l.dependency[kDepW - 1], 0);
    EXPECT_EQ(l.dependency[2 * kDepW - 1], 0);
    // The {!Locked(blue), Open(blue)} pair at level 1: 1 both ways.
    if (l.num_levels >= 2) {
      ASSERT_EQ(l.dependency.size(), 4u * kDepW);
      EXPECT_EQ(l.dependency[2 * kDepW], 1);  // level column
      EXPECT_EQ(l.dependency[3 * kDepW - 1], 1);
      EXPECT_EQ(l.dependency[4 * kDepW - 1], 1);
    } else {
      EXPECT_EQ(l.dependency.size(), 2u * kDepW);
    }
  }
  // The macro ends: toggle the grey door, pick up the key, toggle the blue door, done.
  EXPECT_EQ(steps[12].action, envs::grid::kToggle);
  EXPECT_EQ(steps[15].action, envs::grid::kPickup);
  EXPECT_EQ(steps[27].action, envs::grid::kToggle);
  EXPECT_EQ(steps[28].action, env->done_action());
}

// Level structure per RoomGoal task on real episodes (D-15 traces):
//   k-d   [O], [{O,!L}], [H(key)]  -> key steps L=3, door steps L=2, done L=1
//   d-g   [On], [O(door)]          -> door steps L=2, tile steps L=1, no dependency rows at all
//   k-d-g [On], [{O,!L}], [H(key)] -> key L=3, door L=2, tile L=1
TEST(GridLabels, RoomGoalTraceShapes) {
  struct Case {
    const char* task;
    std::vector<int> levels;  // the level counts in episode order (runs collapsed)
  };
  for (const Case& c : {Case{"roomgoal-kd", {3, 2, 1}}, Case{"roomgoal-dg", {2, 1}},
                        Case{"roomgoal-kdg", {3, 2, 1}}}) {
    auto env = make_env(c.task);
    for (int i = 0; i < 20; ++i) {
      auto ep = record_demonstration(*env, derive_seed(9, "demo", static_cast<uint64_t>(i)), i);
      ASSERT_TRUE(ep.ok()) << c.task;
      std::vector<int> runs;
      for (const Step& st : ep->steps) {
        if (runs.empty() || runs.back() != st.labels.num_levels) {
          runs.push_back(st.labels.num_levels);
        }
        const StepLabels& l = st.labels;
        EXPECT_EQ(l.reachable.back(), 1);
        // Dependency rows exist only for the {Open, !Locked} block, labelled 1 both ways.
        for (size_t r = 0; r < l.dependency.size() / kDepW; ++r) {
          EXPECT_EQ(l.dependency[r * kDepW + kDepW - 1], 1) << c.task;
        }
        if (std::string(c.task) == "roomgoal-dg") {
          EXPECT_TRUE(l.dependency.empty());
        }
      }
      // The done record repeats the last trace ([On] or [O]: L=1).
      EXPECT_EQ(runs, c.levels) << c.task << " demo " << i;
      EXPECT_EQ(ep->steps.back().labels.satisfied.back(), 1);  // the goal holds at the end
    }
  }
}

struct LabelStats {
  int64_t demos = 0, trainable = 0, actions = 0, rejected = 0;
  int64_t by_levels[5] = {0, 0, 0, 0, 0};
  int64_t sat_rows = 0, sat_pos = 0;
};

LabelStats stats_for(const std::string& task, int demos) {
  auto env = make_env(task);
  LabelStats s;
  for (int i = 0; i < demos; ++i) {
    auto ep = record_demonstration(*env, derive_seed(123, "demo", static_cast<uint64_t>(i)), i);
    EXPECT_TRUE(ep.ok());
    if (!ep.ok()) continue;
    ++s.demos;
    s.rejected += ep->rejected;
    s.actions += static_cast<int64_t>(ep->steps.size()) - 1;
    // Trainable steps only: the done record is dropped (D-9).
    for (size_t k = 0; k + 1 < ep->steps.size(); ++k) {
      const StepLabels& l = ep->steps[k].labels;
      ++s.trainable;
      ++s.by_levels[std::min(l.num_levels, 4)];
      for (size_t r = 0; r < l.satisfied.size() / kSatW; ++r) {
        ++s.sat_rows;
        s.sat_pos += l.satisfied[(r + 1) * kSatW - 1];
      }
    }
  }
  return s;
}

// The reference code measured 56/24/20 % levels and ~18 % positive satisfied rows over 10 reference
// episodes (a handful of tasks, whose frozen lock draws dominate). With each target door locked
// with p 1/2 (G-1, D-17), L=1 (unlocked door), L=3 (key) and L=2 (locked door) steps are each about
// a third: measured here 36 / 33 / 31 % and 14.6 % positives (docs/decisions.md D-8).
TEST(GridLabels, DoorKeyStatistics) {
  const LabelStats s = stats_for("doorkey-d2", 400);
  ASSERT_EQ(s.demos, 400);
  const double n = static_cast<double>(s.trainable);
  EXPECT_NEAR(s.by_levels[1] / n, 0.35, 0.08);
  EXPECT_NEAR(s.by_levels[2] / n, 0.32, 0.08);
  EXPECT_NEAR(s.by_levels[3] / n, 0.32, 0.08);
  EXPECT_EQ(s.by_levels[4], 0);
  EXPECT_NEAR(static_cast<double>(s.sat_pos) / s.sat_rows, 0.15, 0.05);
  EXPECT_NEAR(static_cast<double>(s.actions) / s.demos, 25.4, 1.5);  // reference: ~25.4 (D-8)
  EXPECT_LT(s.rejected, 10);                                         // ~0.5 % unsolvable
}

// RoomGoal: no positive satisfied label outside the dropped done records (D-8).
TEST(GridLabels, RoomGoalStatistics) {
  const LabelStats s = stats_for("roomgoal-train", 300);
  ASSERT_EQ(s.demos, 300);
  EXPECT_EQ(s.sat_pos, 0);
  EXPECT_GT(s.sat_rows, 0);
  const double n = static_cast<double>(s.trainable);
  EXPECT_GT(s.by_levels[2] / n, 0.45);  // reference (D-8): 17 / 66 / 17 %; measured 15 / 59 / 26 %
  EXPECT_NEAR(static_cast<double>(s.actions) / s.demos, 13.9, 1.5);  // (15.3 + 12.5) / 2
  const double rejection = static_cast<double>(s.rejected) / (s.demos + s.rejected);
  EXPECT_GT(rejection, 0.12);  // reference (G-12): 17-24 % of RoomGoal instances are unsolvable
  EXPECT_LT(rejection, 0.30);
}

}  // namespace
}  // namespace rpn::data
