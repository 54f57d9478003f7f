// rpn bench grid: grid-world throughput on one core: instance draws (reset), expert
// demonstrations (reset + expert + per-step observation, symbolic state and grid_state, i.e. what
// a recorder reads; labels and file writing are measured by `rpn bench generate`), and A*.

#include <cstdio>

#include "commands.h"
#include "flags.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_tasks.h"

namespace rpn::cli {

int bench_grid(const Context& ctx) {
  FlagParser parser("bench grid", "[--task doorkey-d2] [--demos N]",
                    "Grid throughput on one core, per CPU-second: instance draws, expert\n"
                    "demonstrations with per-step observations, and A* searches.");
  parser.value("task", "a grid task", "doorkey-d2").value("demos", "demonstrations", "5000");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  int n = 0;
  FlagReader reader(*flags);
  if (!reader.read("demos", n, 1, 100'000'000).ok()) {
    return report_error("bench grid", reader.error());
  }
  auto made = envs::grid::make_grid_env(*flags->get("task"));
  if (!made.ok()) return report_error("bench grid", made.error());
  envs::grid::GridEnv& env = **made;

  // 1. Instance draws.
  double t0 = thread_cpu_seconds();
  uint64_t sink = 0;
  for (int i = 0; i < n; ++i) sink += env.reset(derive_seed(0, "bench", i)).steps.size();
  const double reset_s = thread_cpu_seconds() - t0;

  // 2. Expert demonstrations with what a recorder reads before each action.
  t0 = thread_cpu_seconds();
  int solved = 0;
  long long actions = 0;
  for (int i = 0; i < n; ++i) {
    env.reset(derive_seed(0, "bench", i));
    const envs::ExpertResult r = envs::run_expert(env, [&](int, int) {
      sink += env.observe().data.size() + env.symbolic_state().size() + env.extras().size();
    });
    solved += r.ok();
    actions += r.primitive_actions;
  }
  const double expert_s = thread_cpu_seconds() - t0;

  // 3. A*: plans from each instance's start to every pose of the grid.
  t0 = thread_cpu_seconds();
  envs::grid::PosePlanner planner;
  std::vector<int> plan;
  long long searches = 0;
  const int instances = std::max(1, n / 50);
  for (int i = 0; i < instances; ++i) {
    env.reset(derive_seed(0, "bench", i));
    const auto& w = env.world();
    for (int x = 1; x < w.width() - 1; ++x) {
      for (int y = 1; y < w.height() - 1; ++y) {
        for (int d = 0; d < 4; ++d) {
          sink += planner.plan_to(w, {x, y, d}, &plan) ? plan.size() : 0;
          ++searches;
        }
      }
    }
  }
  const double astar_s = thread_cpu_seconds() - t0;

  std::printf("task %s, %d instances (checksum %llu)\n", flags->get("task")->c_str(), n,
              static_cast<unsigned long long>(sink % 1000));
  std::printf("  reset       %10.0f instances/cpu-s\n", n / reset_s);
  std::printf(
      "  expert      %10.0f demos/cpu-s  (%.1f %% solvable, %.2f actions/demo, "
      "%.0f actions/cpu-s)\n",
      n / expert_s, 100.0 * solved / n, static_cast<double>(actions) / n, actions / expert_s);
  std::printf("  A*          %10.0f searches/cpu-s (%lld searches)\n", searches / astar_s,
              searches);
  return kExitOk;
}

}  // namespace rpn::cli
