// rpn bench eval: evaluation throughput (episodes per CPU-second, one worker) and planning
// latency per decision, for the oracle planner and, with --model, the learned one.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_set>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "rpn/base/rng.h"
#include "rpn/base/stats.h"
#include "rpn/base/timer.h"
#include "rpn/envs/expert.h"
#include "rpn/eval/evaluate.h"
#include "rpn/eval/select/planner_select.h"

namespace rpn::cli {

namespace {

int run_one(const Context& ctx, const std::string& task, int episodes,
            const eval::PlannerSelection& sel) {
  eval::EvalOptions o;
  o.trials = episodes;
  o.seeds = 1;
  o.first_seed = 12345;  // a bench seed, not a reported evaluation seed
  o.workers = 1;
  const auto& registry = ctx.tasks;
  auto r = eval::evaluate(
      o, [&registry, task]() { return registry.make(task); }, sel.factory);
  if (!r.ok()) return report_error("bench eval", r.error(), kExitFailure);
  std::printf(
      "%-8s %-12s %5d episodes  %8.1f episodes/cpu-s  success %5.1f %%  "
      "plan p50 %.4f ms  p99 %.4f ms  (%lld decisions, %.1f calls/episode)\n",
      sel.name.c_str(), task.c_str(), episodes, episodes / r->cpu_seconds,
      100 * r->success_rate.mean, r->latency_p50_ms, r->latency_p99_ms,
      static_cast<long long>(r->decisions), r->planner_calls.mean);
  return kExitOk;
}

// The planner called before every macro of expert episodes (the states a successful planner
// passes through, whatever the checkpoint's quality): per-decision CPU time of the calling thread
// (robust on a shared machine; reading it costs ~2 us, a system call, included in these numbers
// only) and wall time. An untrained or weak checkpoint ends its own episodes after one or two
// calls, each on a fresh scene; this measures the steady state, where few crops change between
// decisions.
int run_along_expert(const Context& ctx, const std::string& task, int episodes,
                     const eval::PlannerSelection& sel) {
  auto env_r = ctx.tasks.make(task);
  if (!env_r.ok()) return report_error("bench eval", env_r.error());
  envs::Env& env = **env_r;
  auto planner_r = sel.factory();
  if (!planner_r.ok()) return report_error("bench eval", planner_r.error());
  planning::Planner& planner = **planner_r;
  std::vector<double> cpu_ms, wall_ms;
  // Image observations: how many crops per decision were never seen before in this run (what a
  // planner's crop cache has to encode, docs/decisions.md E-14).
  const bool images = env.observe().shape.size() == 4;
  std::unordered_set<std::string> seen_crops;
  int64_t new_crops = 0;
  for (int e = 0; e < episodes; ++e) {
    auto inst = envs::draw_solvable(env, derive_seed(12345, "bench-expert", e), 100);
    if (!inst.ok()) return report_error("bench eval", inst.error(), kExitFailure);
    auto goal = symbolic::Goal::make(*env.domain(), env.problem().goal);
    if (!goal.ok()) return report_error("bench eval", goal.error(), kExitFailure);
    int last_trace = -1;
    auto hook = [&](int trace, int /*action*/) {
      if (trace == last_trace) return;
      last_trace = trace;
      const Stopwatch wall;
      const double t0 = thread_cpu_seconds();
      (void)planner.plan(env, *goal);
      cpu_ms.push_back(1e3 * (thread_cpu_seconds() - t0));
      wall_ms.push_back(1e3 * wall.seconds());
      if (images) {
        const auto obs = env.observe();
        const size_t crop = obs.data.size() / static_cast<size_t>(obs.shape[0]);
        for (size_t o = 0; o < static_cast<size_t>(obs.shape[0]); ++o) {
          new_crops +=
              seen_crops.emplace(reinterpret_cast<const char*>(obs.data.data()) + o * crop, crop)
                      .second
                  ? 1
                  : 0;
        }
      }
    };
    auto r = envs::run_expert(env, hook);
    if (!r.ok()) {
      return report_error("bench eval", Error{fmt::format("expert: {}", r.reason)}, kExitFailure);
    }
  }
  std::printf(
      "%-8s %-12s along %d expert episodes: %zu decisions  plan cpu p50 %.4f ms  p99 %.4f ms  "
      "wall p50 %.4f ms  p99 %.4f ms",
      sel.name.c_str(), task.c_str(), episodes, cpu_ms.size(), percentile(cpu_ms, 0.5),
      percentile(cpu_ms, 0.99), percentile(wall_ms, 0.5), percentile(wall_ms, 0.99));
  if (images && !cpu_ms.empty()) {
    std::printf("  %.1f new crops per decision", static_cast<double>(new_crops) / cpu_ms.size());
  }
  std::printf("\n");
  return kExitOk;
}

}  // namespace

int bench_eval(const Context& ctx) {
  FlagParser parser("bench eval", "[--task doorkey-d6] [--episodes N] [--model FILE]",
                    "Evaluation throughput on one core (episodes per CPU-second, expert check of\n"
                    "each instance included) and planning latency per decision, p50/p99. Runs the\n"
                    "oracle planner, and the checkpoint's planner when --model is given. Grid and\n"
                    "kitchen tasks (kitchen episodes plan every motion, as rpn eval does).");
  parser.value("task", "task name", "doorkey-d6")
      .value("episodes", "episodes per planner (default 500, kitchen tasks 20)")
      .value("model", "checkpoint file")
      .value("serialization", "paper or reference", "paper")
      .value("max-depth", "regression depth M", "10")
      .toggle("plain-torch", "libtorch instead of the plain-C++ evaluator");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  const std::string task = *flags->get("task");
  auto probe = ctx.tasks.make(task);
  if (!probe.ok()) return report_error("bench eval", probe.error());
  (*probe)->reset(0);
  // Kitchen episodes plan every motion with OMPL: orders of magnitude slower than grid ones.
  const bool kitchen = (*probe)->task().domain == "kitchen";
  int episodes = kitchen ? 20 : 500;
  // The oracle planner (no model), then the checkpoint's with the same options.
  eval::PlannerChoice choice;
  choice.planner = "oracle";
  choice.serialization = *flags->get("serialization");
  FlagReader r(*flags);
  if (flags->has("episodes")) r.read("episodes", episodes, 1, 10'000'000);
  if (!r.read("max-depth", choice.max_depth, 1, 1000).ok()) {
    return report_error("bench eval", r.error());
  }
  auto oracle = eval::select_planner(choice, **probe);
  if (!oracle.ok()) return report_error("bench eval", oracle.error());
  if (int rc = run_one(ctx, task, episodes, *oracle); rc != kExitOk) return rc;

  if (flags->has("model")) {
    choice.planner = "model";
    choice.model = *flags->get("model");
    choice.plain_torch = flags->has("plain-torch");
    auto model = eval::select_planner(choice, **probe);
    if (!model.ok()) return report_error("bench eval", model.error());
    if (int rc = run_one(ctx, task, episodes, *model); rc != kExitOk) return rc;
    if (int rc = run_along_expert(ctx, task, episodes, *model); rc != kExitOk) {
      return rc;
    }
  }
  return kExitOk;
}

}  // namespace rpn::cli
