// rpn eval: seeded evaluation of a planner on a task (docs/cli.md "rpn eval").

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "flags.h"
#include "planner_flags.h"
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
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  auto probe = task_env(*flags, ctx);
  if (!probe.ok()) return report_error("eval", probe.error());

  eval::EvalOptions options;
  FlagReader r(*flags);
  r.read_seed("seed", options.first_seed)
      .read("trials", options.trials, 1, 10'000'000)
      .read("seeds", options.seeds, 1, 1000)
      .read("workers", options.workers, 1, 256)
      .read("max-calls", options.max_planner_calls, 0, 1'000'000);
  if (!r.ok()) return report_error("eval", r.error());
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
  auto planner = select_planner(*flags, **probe);
  if (!planner.ok()) return report_error("eval", planner.error());

  const std::string task_name = *flags->get("task");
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
