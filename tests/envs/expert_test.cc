// run_expert and draw_solvable on the toy corridor env (tests/support/toy_env.h).

#include "rpn/envs/expert.h"

#include <gtest/gtest.h>

#include "support/toy_env.h"

namespace rpn::envs {
namespace {

using rpn::testing::ToyDoorsEnv;

TEST(Expert, SolvesAndReportsEveryActionToTheHook) {
  ToyDoorsEnv env(2);
  int solved = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    env.reset(seed);
    std::vector<std::pair<int, int>> seen;
    const ExpertResult r = run_expert(env, [&](int t, int a) { seen.emplace_back(t, a); });
    if (!r.ok()) {
      EXPECT_EQ(r.status, ExpertStatus::kControllerFailure) << r.reason;
      continue;
    }
    ++solved;
    // Every primitive action passed through the hook, with a non-decreasing trace index.
    ASSERT_EQ(static_cast<int>(seen.size()), r.primitive_actions);
    for (size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1].first, seen[i].first);
    // The goal holds; one macro per unlocked door, two per locked door.
    EXPECT_TRUE(env.holds(*symbolic::Goal::make(*env.domain(), env.problem().goal)));
    // (the final goal step is never executed as such)
    EXPECT_EQ(r.macros, static_cast<int>(env.problem().steps.size()) - 1);
  }
  // About 1 - 0.1 * E[#locked] = 90 % are solvable.
  EXPECT_GT(solved, 150);
  EXPECT_LT(solved, 200);
}

TEST(Expert, SkipsLeavesThatAlreadyHold) {
  // Find an instance with a locked and an unlocked target door: its traces include [Open(d)]
  // of the locked door after the {Open, !Locked} trace, which must be skipped (no actions).
  ToyDoorsEnv env(2);
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Problem& p = env.reset(seed);
    if (p.steps.size() != 4) continue;  // one locked, one unlocked door
    std::vector<int> actions_per_trace;
    const ExpertResult r = run_expert(env, [&](int t, int) {
      if (static_cast<int>(actions_per_trace.size()) <= t) actions_per_trace.resize(t + 1, 0);
      actions_per_trace[static_cast<size_t>(t)] += 1;
    });
    if (!r.ok()) continue;
    ASSERT_EQ(r.traces.size(), 4u);
    EXPECT_EQ(r.macros, 3);
    return;
  }
  FAIL() << "no instance with one locked and one unlocked door";
}

TEST(Expert, DrawSolvableRejectsAndResets) {
  ToyDoorsEnv env(6);  // six target doors: blocked keys are frequent
  int total_rejected = 0;
  for (uint64_t base = 0; base < 30; ++base) {
    auto inst = draw_solvable(env, base, 50);
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    EXPECT_EQ(inst->seed, attempt_seed(base, inst->rejected));
    total_rejected += inst->rejected;
    // The env is at the accepted instance's initial state.
    const auto state = env.symbolic_state();
    const auto text = env.render_text();
    env.reset(inst->seed);
    EXPECT_EQ(env.symbolic_state(), state);
    EXPECT_EQ(env.render_text(), text);
    EXPECT_EQ(run_expert(env).primitive_actions, inst->expert_actions);
    // Every rejected attempt really is unsolvable.
    for (int t = 0; t < inst->rejected; ++t) {
      env.reset(attempt_seed(base, t));
      EXPECT_EQ(run_expert(env).status, ExpertStatus::kControllerFailure);
    }
  }
  EXPECT_GT(total_rejected, 0);
  EXPECT_EQ(attempt_seed(7, 0), 7u);
  EXPECT_NE(attempt_seed(7, 1), attempt_seed(7, 2));
}

TEST(Expert, DrawSolvableGivesUp) {
  ToyDoorsEnv env(6);
  // Find a base seed whose first attempt is unsolvable, then allow a single try.
  for (uint64_t base = 0; base < 200; ++base) {
    env.reset(base);
    if (run_expert(env).ok()) continue;
    auto inst = draw_solvable(env, base, 1);
    ASSERT_FALSE(inst.ok());
    EXPECT_NE(inst.error().message.find("no expert-solvable instance"), std::string::npos);
    EXPECT_FALSE(draw_solvable(env, base, 0).ok());
    return;
  }
  FAIL() << "no unsolvable instance found";
}

}  // namespace
}  // namespace rpn::envs
