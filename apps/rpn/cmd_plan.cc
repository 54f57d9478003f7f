// rpn plan: one episode with every decision's regression trace (docs/cli.md "rpn plan").

#include <cstdio>
#include <filesystem>
#include <string>

#include "commands.h"
#include "flags.h"
#include "planner_flags.h"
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
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  auto env_r = task_env(*flags, ctx);
  if (!env_r.ok()) return report_error("plan", env_r.error());
  envs::Env& env = **env_r;
  eval::RecordOptions o;
  FlagReader r(*flags);
  r.read_seed("seed", o.seed)
      .read("trial", o.trial, 0, int64_t{1} << 40)
      .read("max-calls", o.max_planner_calls, 0, 1'000'000);
  if (!r.ok()) return report_error("plan", r.error());
  auto sel = select_planner(*flags, env);
  if (!sel.ok()) return report_error("plan", sel.error());
  auto inner = sel->factory();
  if (!inner.ok()) return report_error("plan", inner.error());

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
  // The instance is the same draw as `rpn eval` trial T of seed S (eval::draw_trial, E-6).
  auto rec = eval::record_episode(env, **inner, o);
  if (!rec.ok()) return report_error("plan", rec.error(), kExitFailure);
  return kExitOk;
}

}  // namespace rpn::cli
