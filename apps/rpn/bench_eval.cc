// rpn bench eval: evaluation throughput (episodes per CPU-second, one worker) and planning
// latency per decision, for the oracle planner and, with --model, the learned one.

#include <fmt/format.h>

#include <cstdio>

#include "commands.h"
#include "flags.h"
#include "planner_select.h"
#include "rpn/eval/evaluate.h"

namespace rpn::cli {

namespace {

int run_one(const Context& ctx, const std::string& task, int episodes,
            const PlannerSelection& sel) {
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

}  // namespace

int bench_eval(const Context& ctx) {
  FlagParser parser("bench eval", "[--task doorkey-d6] [--episodes N] [--model FILE]",
                    "Evaluation throughput on one core (episodes per CPU-second, expert check of\n"
                    "each instance included) and planning latency per decision, p50/p99. Runs the\n"
                    "oracle planner, and the checkpoint's planner when --model is given.");
  parser.value("task", "task name", "doorkey-d6")
      .value("episodes", "episodes per planner", "500")
      .value("model", "checkpoint file")
      .value("serialization", "paper or reference", "paper")
      .value("max-depth", "regression depth M", "10")
      .toggle("plain-torch", "libtorch instead of the plain-C++ evaluator");
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  const std::string task = *flags->get("task");
  auto probe = ctx.tasks.make(task);
  if (!probe.ok()) return report_error("bench eval", probe.error());
  (*probe)->reset(0);
  auto episodes = flags->get_int("episodes", 1, 10'000'000);
  if (!episodes.ok()) return report_error("bench eval", episodes.error());

  // The oracle planner (no model).
  FlagParser oracle_parser("bench eval", "", "");
  add_planner_flags(oracle_parser);
  auto oracle_flags =
      oracle_parser.parse({"--planner", "oracle", "--serialization", *flags->get("serialization"),
                           "--max-depth", *flags->get("max-depth")});
  if (!oracle_flags.ok()) return report_error("bench eval", oracle_flags.error());
  auto oracle = select_planner(*oracle_flags, **probe);
  if (!oracle.ok()) return report_error("bench eval", oracle.error());
  if (int rc = run_one(ctx, task, static_cast<int>(*episodes), *oracle); rc != kExitOk) return rc;

  if (flags->has("model")) {
    std::vector<std::string> args = {"--model",         *flags->get("model"),
                                     "--serialization", *flags->get("serialization"),
                                     "--max-depth",     *flags->get("max-depth")};
    if (flags->has("plain-torch")) args.push_back("--plain-torch");
    auto model_flags = oracle_parser.parse(args);
    if (!model_flags.ok()) return report_error("bench eval", model_flags.error());
    auto model = select_planner(*model_flags, **probe);
    if (!model.ok()) return report_error("bench eval", model.error());
    if (int rc = run_one(ctx, task, static_cast<int>(*episodes), *model); rc != kExitOk) return rc;
  }
  return kExitOk;
}

}  // namespace rpn::cli
