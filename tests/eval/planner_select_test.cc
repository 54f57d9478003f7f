// eval::select_planner's torch-free paths (the oracle and every error it names before a
// checkpoint is read) and eval::draw_trial, the trial instance `rpn eval` and `rpn plan` share.

#include <gtest/gtest.h>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/eval/episode_record.h"
#include "rpn/eval/evaluate.h"
#include "rpn/eval/select/planner_select.h"
#include "rpn/planning/ground_truth_oracle.h"

namespace rpn::eval {
namespace {

std::unique_ptr<envs::Env> doorkey() {
  auto e = envs::grid::make_grid_env("doorkey-d2");
  EXPECT_TRUE(e.ok());
  (*e)->reset(0);
  return std::unique_ptr<envs::Env>(std::move(*e));
}

TEST(SelectPlanner, OracleFactoryPlansAndHasNoModel) {
  auto env = doorkey();
  PlannerChoice c;
  c.planner = "oracle";
  auto sel = select_planner(c, *env);
  ASSERT_TRUE(sel.ok()) << sel.error().message;
  EXPECT_EQ(sel->name, "oracle");
  EXPECT_TRUE(sel->model.is_null());
  auto a = sel->factory();
  auto b = sel->factory();  // one planner per worker
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->get(), b->get());
  auto inst = draw_trial(*env, 0, 0, 100);
  ASSERT_TRUE(inst.ok());
  auto goal = symbolic::Goal::make(*env->domain(), env->problem().goal);
  ASSERT_TRUE(goal.ok());
  EXPECT_EQ((*a)->plan(*env, *goal).status, planning::PlanStatus::kSubgoal);
}

TEST(SelectPlanner, EachBadChoiceIsOneLineNamingTheFlag) {
  auto env = doorkey();
  auto error = [&](PlannerChoice c) {
    auto sel = select_planner(c, *env);
    return sel.ok() ? std::string("ok") : sel.error().message;
  };
  PlannerChoice oracle;
  oracle.planner = "oracle";
  auto with = [](PlannerChoice c, auto edit) {
    edit(c);
    return c;
  };
  EXPECT_EQ(error(with(oracle, [](auto& c) { c.serialization = "magic"; })),
            "--serialization: 'magic' is not one of paper, reference");
  EXPECT_EQ(error(with(oracle, [](auto& c) { c.tie_break = "bogus"; })),
            "--tie-break: 'bogus' is not one of auto, lowest, networkx, highest, progress");
  EXPECT_EQ(error(with(oracle, [](auto& c) { c.max_depth = 0; })),
            "option '--max-depth': 0 is outside [1, 1000]");
  EXPECT_EQ(error(with(oracle, [](auto& c) { c.model = "x.pt"; })),
            "--planner oracle takes no --model");
  EXPECT_EQ(error(with(oracle, [](auto& c) { c.planner = "magic"; })),
            "--planner: 'magic' is not one of model, oracle");
  EXPECT_EQ(error(PlannerChoice{}), "--model is required (or use --planner oracle)");
  // The plan options come first: a bad serialization is named even without a model.
  EXPECT_EQ(error(with(PlannerChoice{}, [](auto& c) { c.serialization = "x"; })),
            "--serialization: 'x' is not one of paper, reference");
}

TEST(DrawTrial, IsTheEvalSeedSchemeAndWhatRecordEpisodeRuns) {
  auto env = doorkey();
  for (uint64_t seed : {0u, 7u}) {
    for (uint64_t trial : {0u, 1u, 5u}) {
      auto got = draw_trial(*env, seed, trial, 1000);
      auto want = envs::draw_solvable(*env, derive_seed(seed, "eval", trial), 1000);
      ASSERT_TRUE(got.ok() && want.ok());
      EXPECT_EQ(got->seed, want->seed);
      EXPECT_EQ(got->rejected, want->rejected);
      auto oracle = planning::make_oracle_planner(env->domain(), {});
      ASSERT_TRUE(oracle.ok());
      RecordOptions o;
      o.seed = seed;
      o.trial = static_cast<int64_t>(trial);
      auto rec = record_episode(*env, **oracle, o);
      ASSERT_TRUE(rec.ok()) << rec.error().message;
      EXPECT_EQ(rec->instance_seed, got->seed);
      EXPECT_EQ(rec->rejected, got->rejected);
    }
  }
}

}  // namespace
}  // namespace rpn::eval
