// GridEnv behind the Env seam, the task registry (docs/decisions.md G-15), the Gymnasium-shaped
// interface, extras, renders and execute()'s before_action hook.

#include <gtest/gtest.h>

#include "envs/grid/grid_test_util.h"
#include "rpn/base/hash.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_env.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/envs/task_registry.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::grid {
namespace {

TEST(GridTasks, RegistryHasEveryTaskAndDomain) {
  TaskRegistry reg;
  register_grid_tasks(reg);
  const std::vector<std::string> want = {
      "doorkey-d1", "doorkey-d2",  "doorkey-d3",  "doorkey-d4",   "doorkey-d5",
      "doorkey-d6", "roomgoal-kd", "roomgoal-dg", "roomgoal-kdg", "roomgoal-train"};
  ASSERT_EQ(reg.tasks().size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(reg.tasks()[i].name, want[i]);
    EXPECT_EQ(reg.tasks()[i].max_planner_calls, 100);
    auto env = reg.make(want[i]);
    ASSERT_TRUE(env.ok()) << env.error().message;
    const Problem& p = (*env)->reset(3);
    EXPECT_FALSE(p.goal.empty());
    EXPECT_EQ(p.steps.back(), p.goal);
    const Observation obs = (*env)->observe();
    const bool dk = want[i].rfind("doorkey", 0) == 0;
    EXPECT_EQ(obs.shape, (std::vector<int64_t>{dk ? 12 : 18, dk ? 69 : 101}));
    EXPECT_EQ(obs.data.size(), static_cast<size_t>(obs.shape[0] * obs.shape[1]));
    EXPECT_EQ((*env)->symbolic_state().size(), static_cast<size_t>(dk ? 60 : 90));
  }
  EXPECT_TRUE(reg.domain("doorkey").ok());
  EXPECT_TRUE(reg.domain("roomgoal").ok());
  EXPECT_FALSE(make_grid_env("doorkey-d7").ok());
  EXPECT_NE(make_grid_env("doorkey-d7").error().message.find("doorkey-d6"), std::string::npos);
}

TEST(GridDomains, Symbols) {
  const auto& dk = *doorkey_domain();
  ASSERT_EQ(dk.num_objects(), 12);
  EXPECT_EQ(dk.object(0).name, "door_red");
  EXPECT_EQ(dk.object(7).name, "key_yellow");
  EXPECT_EQ(dk.object(8).name, "door_purple");
  EXPECT_EQ(dk.object(11).name, "key_grey");
  const auto& rg = *roomgoal_domain();
  ASSERT_EQ(rg.num_objects(), 18);
  EXPECT_EQ(rg.object(2).name, "floor_red");
  EXPECT_EQ(rg.object(2).type, "floor");
  EXPECT_EQ(rg.object(17).name, "floor_grey");
  for (const auto* d : {&dk, &rg}) {
    ASSERT_EQ(d->num_predicates(), 5);
    EXPECT_EQ(d->num_entities(), d->num_objects());
    const char* names[] = {"Locked", "Open", "On", "Holding", "Missing"};
    const char* codes[] = {"is_locked", "is_open", "on", "holding", "missing"};
    for (int p = 0; p < 5; ++p) {
      EXPECT_EQ(d->predicate(p).name, names[p]);
      EXPECT_EQ(d->predicate(p).code, codes[p]);
      EXPECT_EQ(d->predicate(p).arity, 1);
    }
  }
  auto g = symbolic::parse_goal(dk, "Open(door_red) & !Locked(door_red) & Holding(key_blue)");
  EXPECT_TRUE(g.ok());
}

TEST(GridEnv, ResetIsAFunctionOfTheSeed) {
  auto a = make_grid_env("roomgoal-train");
  auto b = make_grid_env("roomgoal-train");
  ASSERT_TRUE(a.ok() && b.ok());
  (*a)->reset(1);
  (*a)->reset(2);
  (*b)->reset(2);
  EXPECT_EQ((*a)->world().hash(), (*b)->world().hash());
  EXPECT_EQ((*a)->observe().data, (*b)->observe().data);
  EXPECT_EQ((*a)->render_text(), (*b)->render_text());
}

TEST(GridEnv, ExecuteCallsTheHookBeforeEachAction) {
  auto env = make_grid_env("doorkey-d1");
  ASSERT_TRUE(env.ok());
  GridEnv& e = **env;
  // Find a seed whose single task door is unlocked and reachable.
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Problem& p = e.reset(seed);
    if (p.steps.size() != 2) continue;  // locked: [Holding], [Open, !Locked], goal
    auto goal = symbolic::Goal::make(*e.domain(), p.goal);
    ASSERT_TRUE(goal.ok());
    std::vector<int> seen;
    std::vector<uint64_t> hashes;
    const MacroOutcome out = e.execute(*goal, [&](int a) {
      seen.push_back(a);
      hashes.push_back(e.world().hash());
    });
    if (out.status != MacroStatus::kOk) continue;
    EXPECT_EQ(out.primitive_actions, static_cast<int>(seen.size()));
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.back(), kToggle);
    // The hook saw the state before each action: all different (each action changes the pose or
    // the door), and the final state differs from the last one seen.
    EXPECT_NE(hashes.back(), e.world().hash());
    EXPECT_TRUE(e.holds(*goal));
    return;
  }
  FAIL() << "no solvable unlocked D=1 instance in 100 seeds";
}

TEST(GridEnv, GymInterface) {
  auto env = make_grid_env("doorkey-d1");
  ASSERT_TRUE(env.ok());
  GridEnv& e = **env;
  const Observation first = e.gym_reset(5);
  EXPECT_EQ(first.shape, (std::vector<int64_t>{12, 69}));
  EXPECT_EQ(e.action_names().size(), 7u);
  EXPECT_EQ(e.action_names()[2], "forward");
  EXPECT_EQ(e.action_names()[e.done_action()], "done");
  const GymStep s = e.step(kLeft);
  EXPECT_EQ(s.info.step_count, 1);
  EXPECT_FALSE(s.terminated);
  EXPECT_FALSE(s.truncated);
  EXPECT_NE(s.observation.data, first.data);  // turning changes the egocentric offsets
  EXPECT_EQ(e.max_steps(), 484);
  // Drive the door open by hand with a hand-made state: agent facing an unlocked task door.
  GridWorld w = testing::blank_world(Layout::kDoorKey);
  testing::put_door(w, Layout::kDoorKey, testing::kRed, 6, 5, false, false);
  w.set_agent(5, 5, 0);
  Problem p;
  p.goal = {{door_object(Layout::kDoorKey, testing::kRed), kOpen, true}};
  p.steps = {p.goal};
  e.set_state(w, p);
  GymStep t = e.step(kForward);
  EXPECT_TRUE(t.info.stuck);
  EXPECT_FALSE(t.terminated);
  t = e.step(kToggle);
  EXPECT_TRUE(t.terminated);
}

TEST(GridEnv, ExtrasAndRenders) {
  auto env = make_grid_env("roomgoal-kdg");
  ASSERT_TRUE(env.ok());
  (*env)->reset(11);
  const auto extras = (*env)->extras();
  ASSERT_EQ(extras.size(), 1u);
  EXPECT_EQ(extras[0].name, "grid_state");
  EXPECT_EQ(extras[0].shape, (std::vector<int64_t>{13, 13, 3}));
  const GridWorld& w = (*env)->world();
  const size_t agent = (static_cast<size_t>(w.agent_x()) * 13 + w.agent_y()) * 3;
  EXPECT_EQ(extras[0].data[agent], 255.0f);
  EXPECT_EQ(extras[0].data[agent + 1], static_cast<float>(w.agent_dir()));
  const Image img = (*env)->render_image();
  EXPECT_EQ(img.width, 13 * 24);
  EXPECT_EQ(img.height, 13 * 24);
  // A wall pixel is grey; the agent cell contains pure red.
  EXPECT_EQ(img.at(2, 2)[0], 100);
  bool red = false;
  for (int y = 0; y < 24; ++y) {
    for (int x = 0; x < 24; ++x) {
      const uint8_t* p = img.at(w.agent_x() * 24 + x, w.agent_y() * 24 + y);
      red = red || (p[0] == 255 && p[1] == 0 && p[2] == 0);
    }
  }
  EXPECT_TRUE(red);
  const std::string text = (*env)->render_text();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 13);
  EXPECT_EQ(text.size(), 13u * 27u);
}

}  // namespace
}  // namespace rpn::envs::grid

namespace rpn::envs::grid {
namespace {

// A pinned hash of expert rollouts (seed, every action, the final world) for a few seeds per
// domain: a change of sampling, A* tie-break or controller shows up here (update deliberately).
uint64_t rollout_hash(const char* task, int seeds) {
  auto env = make_grid_env(task);
  EXPECT_TRUE(env.ok());
  Hasher h;
  for (int s = 0; s < seeds; ++s) {
    (*env)->reset(static_cast<uint64_t>(s));
    const ExpertResult r = run_expert(**env, [&](int trace, int action) {
      h.add(trace);
      h.add(action);
    });
    h.add(static_cast<int>(r.status));
    h.add((*env)->world().hash());
  }
  return h.digest();
}

TEST(GridEnv, ExpertRolloutsPinned) {
  EXPECT_EQ(rollout_hash("doorkey-d2", 10), rollout_hash("doorkey-d2", 10));
  EXPECT_EQ(rollout_hash("doorkey-d2", 10), 5801034668898600817u);
  EXPECT_EQ(rollout_hash("roomgoal-kdg", 10), 2354315964324760621u);
}

}  // namespace
}  // namespace rpn::envs::grid
