// The expert (envs/expert.h) on 500 fresh instances per grid task, against the reference
// behaviour measured by running the reference code (docs/decisions.md G-12): expert-solvable rate
// and mean primitive actions (excluding done). Observed values are printed; bounds are ~3-4
// standard errors around the reference numbers.

#include <gtest/gtest.h>

#include <cstdio>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_tasks.h"

namespace rpn::envs::grid {
namespace {

struct Stats {
  double solvable = 0;
  double mean_actions = 0;
  int max_actions = 0;
};

Stats run(const char* task, int n) {
  auto env = make_grid_env(task);
  EXPECT_TRUE(env.ok());
  int ok = 0, actions = 0, max_actions = 0;
  for (int i = 0; i < n; ++i) {
    (*env)->reset(derive_seed(0, "expert-stats", static_cast<uint64_t>(i)));
    const ExpertResult r = run_expert(**env);
    if (!r.ok()) {
      EXPECT_EQ(r.status, ExpertStatus::kControllerFailure) << task << ": " << r.reason;
      continue;
    }
    ++ok;
    actions += r.primitive_actions;
    max_actions = std::max(max_actions, r.primitive_actions);
  }
  Stats s{static_cast<double>(ok) / n, static_cast<double>(actions) / std::max(ok, 1), max_actions};
  std::printf("%-14s solvable %.3f  mean actions %.2f  max %d  (n=%d)\n", task, s.solvable,
              s.mean_actions, s.max_actions, n);
  return s;
}

TEST(GridExpert, DoorKeyMatchesReference) {
  const Stats d2 = run("doorkey-d2", 500);
  EXPECT_GT(d2.solvable, 0.98);  // reference ~99.5 %
  EXPECT_NEAR(d2.mean_actions, 25.4, 1.5);
  const Stats d4 = run("doorkey-d4", 500);
  EXPECT_GT(d4.solvable, 0.97);  // ~99-99.6 %
  EXPECT_NEAR(d4.mean_actions, 50.7, 2.5);
  const Stats d6 = run("doorkey-d6", 500);
  EXPECT_GT(d6.solvable, 0.97);  // ~99.5 %
  EXPECT_NEAR(d6.mean_actions, 77.8, 3.5);
}

TEST(GridExpert, RoomGoalMatchesReference) {
  const Stats kd = run("roomgoal-kd", 500);
  EXPECT_NEAR(kd.solvable, 0.83, 0.06);
  EXPECT_NEAR(kd.mean_actions, 15.3, 1.2);
  const Stats dg = run("roomgoal-dg", 500);
  EXPECT_NEAR(dg.solvable, 0.765, 0.06);
  EXPECT_NEAR(dg.mean_actions, 12.5, 1.2);
  const Stats kdg = run("roomgoal-kdg", 500);
  EXPECT_NEAR(kdg.solvable, 0.83, 0.06);
  EXPECT_NEAR(kdg.mean_actions, 19.6, 1.5);
}

}  // namespace
}  // namespace rpn::envs::grid

namespace rpn::envs::grid {
namespace {

TEST(GridExpert, EveryOtherTaskIsSolvedOrAControllerFailure) {
  // D = 1, 3, 5 interpolate the measured D = 2, 4, 6 (~99.5 % solvable); the training mix sits
  // between k-d and d-g (~80 %).
  for (const char* t : {"doorkey-d1", "doorkey-d3", "doorkey-d5"}) {
    const Stats s = run(t, 500);
    EXPECT_GT(s.solvable, 0.97) << t;
  }
  const Stats mix = run("roomgoal-train", 500);
  EXPECT_NEAR(mix.solvable, 0.79, 0.06);
  EXPECT_NEAR(mix.mean_actions, (15.3 + 12.5) / 2, 1.5);
}

}  // namespace
}  // namespace rpn::envs::grid
