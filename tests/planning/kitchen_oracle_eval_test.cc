// The oracle planner on real kitchen episodes (motion planning, as `rpn eval` runs them): a few
// trials of every kitchen-iI-dD task through eval::evaluate, all of which must succeed. The
// full-size measurement (>= 200 trials per task) is in docs/results.md.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "rpn/envs/kitchen/kitchen_tasks.h"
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

}  // namespace
}  // namespace rpn::eval
