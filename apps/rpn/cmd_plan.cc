// rpn plan: one episode with every decision's regression trace (docs/cli.md "rpn plan").

#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.h"
#include "flags.h"
#include "planner_select.h"
#include "rpn/base/files.h"
#include "rpn/eval/episode_record.h"

namespace rpn::cli {

int cmd_plan(const Context& ctx) {
  FlagParser parser(
      "plan", "--task TASK (--model FILE | --planner oracle) [--seed S] [--trial T] [--frames DIR]",
      "Run one episode and print, for every planner call, the goal, the serialized blocks, the\n"
      "chain of predicted preconditions, the reachable subgoal and the controller's outcome.\n"
      "The instance is trial T of evaluation seed S, exactly as `rpn eval --seed S` runs it.\n"
      "--html DIR writes the frames and DIR/index.html, a viewer of the episode: the frames with\n"
      "a slider and, beside each, the call's trace, subgoal and outcome (kitchen: its crops).");
  parser.value("task", "task name (rpn list)")
      .value("seed", "evaluation seed", "0")
      .value("trial", "trial index within the seed", "0")
      .value("max-calls", "planner calls (0: the task's limit)", "0")
      .value("frames", "directory for one PNG per primitive step and episode.gif")
      .value("html", "directory for the frames, episode.gif and index.html (an episode viewer)");
  add_planner_flags(parser);
  int exit_code = kExitOk;
  auto flags = parse_or_exit(parser, ctx, exit_code);
  if (!flags) return exit_code;
  auto task = flags->require("task");
  if (!task.ok()) return report_error("plan", task.error());
  auto env_r = ctx.tasks.make(*task);
  if (!env_r.ok()) return report_error("plan", env_r.error());
  envs::Env& env = **env_r;
  auto seed = flags->get_seed("seed");
  if (!seed.ok()) return report_error("plan", seed.error());
  auto trial = flags->get_int("trial", 0, int64_t{1} << 40);
  auto calls = flags->get_int("max-calls", 0, 1'000'000);
  for (const auto* r : {&trial, &calls}) {
    if (!r->ok()) return report_error("plan", r->error());
  }
  env.reset(0);  // a valid state for the checkpoint's observation-shape check
  auto sel = select_planner(*flags, env);
  if (!sel.ok()) return report_error("plan", sel.error());
  auto inner = sel->factory();
  if (!inner.ok()) return report_error("plan", inner.error());

  eval::RecordOptions o;
  o.seed = static_cast<uint64_t>(*seed);
  o.trial = *trial;
  o.max_planner_calls = static_cast<int>(*calls);
  if (flags->has("frames")) o.dir = *flags->get("frames");
  o.html = flags->has("html");
  if (o.html) {
    const std::filesystem::path dir = *flags->get("html");
    if (!o.dir.empty() && o.dir != dir) {
      return report_error("plan", Error{"--frames and --html name different directories"});
    }
    o.dir = dir;
  }
  if (!o.dir.empty()) {
    // Before the episode: an unwritable directory is an input error (exit 2), not a failed job.
    if (auto st = check_output_directory(o.dir, o.html ? "--html" : "--frames"); !st.ok()) {
      return report_error("plan", st.error());
    }
  }
  o.print = [](const std::string& text) { std::fputs(text.c_str(), stdout); };
  // The instance is the same draw as `rpn eval` trial T of seed S (expert-solvable, D-4).
  auto rec = eval::record_episode(env, **inner, o);
  if (!rec.ok()) return report_error("plan", rec.error(), kExitFailure);
  return kExitOk;
}

}  // namespace rpn::cli
