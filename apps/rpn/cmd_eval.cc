// rpn eval: seeded evaluation of a planner on a task (docs/cli.md "rpn eval").

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "flags.h"
#include "planner_select.h"
#include "rpn/base/files.h"
#include "rpn/base/provenance.h"
#include "rpn/eval/evaluate.h"

namespace rpn::cli {

int cmd_eval(const Context& ctx) {
  FlagParser parser(
      "eval", "--task TASK (--model FILE | --planner oracle) [options]",
      "Evaluate a planner on fresh expert-solvable instances of a task: success rate and subgoal\n"
      "completion (mean and standard error over the evaluation seeds), the paper's error\n"
      "breakdown, primitive actions, planner calls, planning latency. Prints a table; --out\n"
      "writes the results JSON (docs/data-format.md).");
  parser.value("task", "task name (rpn list)")
      .value("trials", "trials per evaluation seed", "1000")
      .value("seeds", "number of evaluation seeds", "5")
      .value("seed", "first evaluation seed (seeds are seed .. seed + seeds - 1)", "0")
      .value("workers", "worker threads (results do not depend on it)", "1")
      .value("max-calls", "planner calls per episode (0: the task's limit, 100 for the grid)", "0")
      .value("out", "results JSON file")
      .toggle("force", "overwrite an existing --out file")
      .toggle("freeze-distractors",
              "grid ablation: the reference's frozen distractor doors (docs/decisions.md A-1)")
      .toggle("progress", "show a progress bar on stderr");
  add_planner_flags(parser);
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  auto task = flags->require("task");
  if (!task.ok()) return report_error("eval", task.error());
  auto probe = ctx.tasks.make(*task);
  if (!probe.ok()) return report_error("eval", probe.error());

  eval::EvalOptions options;
  auto trials = flags->get_int("trials", 1, 10'000'000);
  auto seeds = flags->get_int("seeds", 1, 1000);
  auto seed = flags->get_seed("seed");
  if (!seed.ok()) return report_error("eval", seed.error());
  auto workers = flags->get_int("workers", 1, 256);
  auto calls = flags->get_int("max-calls", 0, 1'000'000);
  for (const auto* r : {&trials, &seeds, &workers, &calls}) {
    if (!r->ok()) return report_error("eval", r->error());
  }
  options.trials = static_cast<int>(*trials);
  options.seeds = static_cast<int>(*seeds);
  options.first_seed = *seed;
  options.workers = static_cast<int>(*workers);
  options.max_planner_calls = static_cast<int>(*calls);
  options.progress = flags->has("progress");
  options.freeze_distractors = flags->has("freeze-distractors");
  if (auto st = options.validate(); !st.ok()) return report_error("eval", st.error());

  std::filesystem::path out;
  if (flags->has("out")) {
    out = *flags->get("out");
    if (auto st = check_output_file(out, flags->has("force")); !st.ok()) {
      return report_error("eval", st.error());
    }
  }
  (*probe)->reset(0);  // a valid state for the checkpoint's observation-shape check
  auto planner = select_planner(*flags, **probe);
  if (!planner.ok()) return report_error("eval", planner.error());

  const std::string task_name = *task;
  const auto& registry = ctx.tasks;
  auto report = eval::evaluate(
      options, [&registry, task_name]() { return registry.make(task_name); }, planner->factory);
  if (!report.ok()) return report_error("eval", report.error(), kExitFailure);
  std::printf("%s", eval::format_report(*report).c_str());
  if (!out.empty()) {
    const auto j = eval::report_to_json(*report, provenance_json(ctx.command_line), planner->model);
    auto st = write_file_atomic(out, j.dump(2) + "\n");
    if (!st.ok()) return report_error("eval", st.error(), kExitFailure);
    std::printf("wrote %s\n", out.string().c_str());
  }
  return kExitOk;
}

}  // namespace rpn::cli
