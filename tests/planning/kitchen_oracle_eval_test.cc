// The oracle planner on real kitchen episodes (motion planning, as `rpn eval` runs them): the
// first 20 trials of evaluation seed 0 on every kitchen-iI-dD task through eval::evaluate, all of
// which must succeed, and replays of single trials that used to fail. The full-size measurement
// (200 and 1000 trials per task) is in docs/results.md.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <span>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/kitchen/task_registration.h"
#include "rpn/eval/episode.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/ground_truth_oracle.h"

namespace rpn::eval {
namespace {

TEST(KitchenOracleEval, EveryTaskSucceeds) {
  envs::TaskRegistry registry;
  envs::kitchen::register_kitchen_tasks(registry);
  EvalOptions options;
  // 18 x 20 episodes (about 16 CPU-s); every one must succeed. The target is >= 99 % per task,
  // so a failure among a task's first 20 trials is a regression to look at (the 200-trial runs
  // of docs/results.md have none there).
  options.trials = 20;
  options.seeds = 1;
  options.workers = 2;
  for (int i = 1; i <= 6; ++i) {
    for (int d = 1; d <= 3; ++d) {
      const std::string task = fmt::format("kitchen-i{}-d{}", i, d);
      auto probe = registry.make(task);
      ASSERT_TRUE(probe.ok()) << task;
      const symbolic::DomainPtr domain = (*probe)->domain();
      auto report = evaluate(
          options, [&]() { return registry.make(task); },
          [domain]() { return planning::make_oracle_planner(domain); });
      ASSERT_TRUE(report.ok()) << task << ": " << report.error().message;
      const SeedStats& s = report->per_seed.at(0);
      std::string outcomes;
      for (const Outcome o : kAllOutcomes) {
        const int n = s.outcomes[static_cast<size_t>(o)];
        if (n > 0) outcomes += fmt::format(" {} {}", outcome_name(o), n);
      }
      EXPECT_EQ(s.outcomes[static_cast<size_t>(Outcome::kSuccess)], options.trials)
          << task << ":" << outcomes;
      EXPECT_DOUBLE_EQ(s.subgoal_completion, 1.0) << task;
    }
  }
}

struct TrialCase {
  const char* task;
  uint64_t trial;
};

// Replays trial `trial` of evaluation seed 0 as `rpn plan --planner oracle --seed 0 --trial N`
// does; each must succeed.
void expect_trials_succeed(std::span<const TrialCase> cases) {
  envs::TaskRegistry registry;
  envs::kitchen::register_kitchen_tasks(registry);
  for (const auto& c : cases) {
    auto env = registry.make(c.task);
    ASSERT_TRUE(env.ok()) << c.task;
    auto planner = planning::make_oracle_planner((*env)->domain());
    ASSERT_TRUE(planner.ok()) << c.task;
    auto inst = envs::draw_solvable(**env, derive_seed(0, "eval", c.trial), 1000);
    ASSERT_TRUE(inst.ok()) << c.task;
    EpisodeOptions eo;
    eo.max_planner_calls = (*env)->task().max_planner_calls;
    const EpisodeResult r = run_episode(**env, **planner, eo);
    EXPECT_EQ(r.outcome, Outcome::kSuccess)
        << c.task << " trial " << c.trial << ": " << outcome_name(r.outcome) << " " << r.detail;
  }
}

// Trials of the 3600-episode measurement where lifting a plate next to the stove brought its top
// under the base of a fruit overhanging the pan and the integrity check failed the pick
// (docs/decisions.md K-15). The pick now rejects a hover that breaks the support relation and
// lifts higher.
TEST(KitchenOracleEval, PickLiftKeepsSupports) {
  const TrialCase cases[] = {{"kitchen-i4-d3", 136}, {"kitchen-i5-d1", 136}, {"kitchen-i6-d3", 99}};
  expect_trials_succeed(cases);
}

// The orange on the table close beside the loaded pan on the stove: neither palm orientation of
// the reference's four grasps fits between them ("pick(orange): no grasp of 4 works"); one of the
// intermediate yaws does (docs/decisions.md K-16).
TEST(KitchenOracleEval, GraspBesideTheLoadedPan) {
  const TrialCase cases[] = {{"kitchen-i6-d1", 60}, {"kitchen-i6-d2", 60}, {"kitchen-i6-d3", 60}};
  expect_trials_succeed(cases);
}

// The pan placed on the stove beside the loaded pot: every collision-free placement needed a
// planned descent, and the straight retreat of the empty hand hit the pot's load ("place(pan,
// stove): no path to 5 collision-free placements"); the hand now retreats along the descent
// (docs/decisions.md K-16).
TEST(KitchenOracleEval, PlaceRetreatsAlongTheDescent) {
  const TrialCase cases[] = {{"kitchen-i6-d1", 69}};
  expect_trials_succeed(cases);
}

}  // namespace
}  // namespace rpn::eval
