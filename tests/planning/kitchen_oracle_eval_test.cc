// The oracle planner on real kitchen episodes (motion planning, as `rpn eval` runs them): a few
// trials of every kitchen-iI-dD task through eval::evaluate, all of which must succeed. The
// full-size measurement (>= 200 trials per task) is in docs/results.md.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/kitchen/kitchen_tasks.h"
#include "rpn/eval/episode.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/ground_truth_oracle.h"

namespace rpn::eval {
namespace {

TEST(KitchenOracleEval, EveryTaskSucceeds) {
  envs::TaskRegistry registry;
  envs::kitchen::register_kitchen_tasks(registry);
  EvalOptions options;
  options.trials = 3;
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

// Trials of the 3600-episode measurement where lifting a plate next to the stove brought its top
// under the base of a fruit overhanging the pan and the integrity check failed the pick
// (docs/decisions.md K-15). The pick now rejects a hover that breaks the support relation and
// lifts higher; each trial is replayed as `rpn plan --planner oracle --seed 0 --trial N` does.
TEST(KitchenOracleEval, PickLiftKeepsSupports) {
  envs::TaskRegistry registry;
  envs::kitchen::register_kitchen_tasks(registry);
  const struct {
    const char* task;
    uint64_t trial;
  } cases[] = {{"kitchen-i4-d3", 136}, {"kitchen-i5-d1", 136}, {"kitchen-i6-d3", 99}};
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

}  // namespace
}  // namespace rpn::eval
