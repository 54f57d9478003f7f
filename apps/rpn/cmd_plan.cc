// rpn plan: one episode with every decision's regression trace (docs/cli.md "rpn plan").

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "crop_sheet.h"
#include "flags.h"
#include "planner_select.h"
#include "rpn/base/files.h"
#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/eval/episode.h"
#include "rpn/symbolic/goal_text.h"
#include "rpn/viz/episode_viewer.h"
#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "rpn/viz/raster.h"

namespace rpn::cli {

namespace {

// Passes calls through and remembers the latest subgoal, so frames can be labelled with it.
class LabellingPlanner final : public planning::Planner {
 public:
  explicit LabellingPlanner(std::unique_ptr<planning::Planner> inner) : inner_(std::move(inner)) {}
  std::string_view name() const override { return inner_->name(); }
  planning::PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) override {
    ++calls;
    if (keep_crops) {
      const envs::Observation obs = env.observe();
      crops = is_crop_observation(obs) ? contact_sheet(obs, *env.domain()) : Image();
    }
    auto r = inner_->plan(env, goal);
    label = r.status == planning::PlanStatus::kSubgoal
                ? symbolic::format_goal(*env.domain(), r.subgoal)
                : std::string(planning::plan_status_name(r.status));
    return r;
  }
  std::string label;
  int calls = 0;            // plan() calls so far
  bool keep_crops = false;  // keep the object crops the latest call saw (rpn plan --html)
  Image crops;              // empty for observations that are not crops

 private:
  std::unique_ptr<planning::Planner> inner_;
};

// The env's image with a white strip on top holding `text` (cut to fit).
Image labelled_frame(const envs::Env& env, const std::string& text) {
  const Image img = env.render_image();
  constexpr int kStrip = 12;
  Image out = viz::filled(img.width, img.height + kStrip, viz::kWhite);
  viz::blit(out, img, 0, kStrip);
  std::string t = text;
  while (!t.empty() && viz::text_size(t).width > img.width - 4) t.pop_back();
  viz::draw_text(out, 2, 2, t, viz::kBlack);
  return out;
}

}  // namespace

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
  LabellingPlanner planner(std::move(*inner));

  // The instance: the same draw as `rpn eval` trial T of seed S (expert-solvable, G3).
  const uint64_t base =
      derive_seed(static_cast<uint64_t>(*seed), "eval", static_cast<uint64_t>(*trial));
  auto inst = envs::draw_solvable(env, base, 1000);
  if (!inst.ok()) return report_error("plan", inst.error(), kExitFailure);
  const auto& domain = *env.domain();
  auto goal = symbolic::Goal::make(domain, env.problem().goal);
  std::printf("task %s  seed %llu  trial %lld  instance %llu (%d rejected)  planner %s\n",
              task->c_str(), static_cast<unsigned long long>(*seed), static_cast<long long>(*trial),
              static_cast<unsigned long long>(inst->seed), inst->rejected,
              std::string(planner.name()).c_str());
  std::printf("goal %s\n%s\n", symbolic::format_goal(domain, *goal).c_str(),
              env.render_text().c_str());

  std::filesystem::path frames;
  if (flags->has("frames")) frames = *flags->get("frames");
  const bool html = flags->has("html");
  if (html) {
    const std::filesystem::path dir = *flags->get("html");
    if (!frames.empty() && frames != dir) {
      return report_error("plan", Error{"--frames and --html name different directories"});
    }
    frames = dir;
    planner.keep_crops = true;
  }
  if (!frames.empty()) {
    // Before the episode: an unwritable directory is an input error (exit 2), not a failed job.
    if (auto st = check_output_directory(frames, html ? "--html" : "--frames"); !st.ok()) {
      return report_error("plan", st.error());
    }
  }
  viz::EpisodeView view;
  std::vector<Image> images;
  Status frame_status;
  int step = 0;
  auto save_frame = [&](const std::string& label) {
    if (frames.empty() || !frame_status.ok()) return;
    Image img = labelled_frame(env, label);
    const std::string name = fmt::format("step_{:04d}.png", step++);
    frame_status = viz::write_png(img, frames / name);
    images.push_back(std::move(img));
    view.frames.push_back({name, planner.calls - 1, label});
  };

  eval::EpisodeOptions eo;
  eo.max_planner_calls = *calls > 0 ? static_cast<int>(*calls) : env.task().max_planner_calls;
  eo.before_action = [&](int) { save_frame(planner.label); };
  eo.on_decision = [&](const eval::Decision& d) {
    const std::string trace = planning::format_plan(domain, d.plan);
    std::printf("call %d (%.3f ms):\n%s", d.call, d.latency_ms, trace.c_str());
    std::string outcome;
    if (d.executed) {
      const char* st = d.macro.status == envs::MacroStatus::kOk        ? "ok"
                       : d.macro.status == envs::MacroStatus::kBadGoal ? "Bad Goal"
                                                                       : "Controller failure";
      outcome = fmt::format("controller: {}, {} primitive actions{}{}", st,
                            d.macro.primitive_actions, d.macro.detail.empty() ? "" : ": ",
                            d.macro.detail);
      std::printf("  %s\n", outcome.c_str());
    } else {
      outcome = fmt::format("planner: {}", planning::plan_status_name(d.plan.status));
    }
    if (html) {
      viz::ViewCall c{fmt::format("call {} ({:.3f} ms)", d.call, d.latency_ms), trace, outcome, ""};
      if (!planner.crops.rgb.empty() && frame_status.ok()) {
        c.image = fmt::format("crops_{:03d}.png", d.call);
        frame_status = viz::write_png(planner.crops, frames / c.image);
      }
      view.calls.push_back(std::move(c));
    }
  };
  const auto r = eval::run_episode(env, planner, eo);
  save_frame(std::string(eval::outcome_name(r.outcome)));
  std::printf(
      "%s\noutcome %s%s%s  planner calls %d  macros %d  primitive actions %d  "
      "subgoal completion %.2f\n",
      env.render_text().c_str(), std::string(eval::outcome_name(r.outcome)).c_str(),
      r.detail.empty() ? "" : ": ", r.detail.c_str(), r.planner_calls, r.macros,
      r.primitive_actions, r.subgoal_completion);
  if (!frames.empty()) {
    if (!frame_status.ok()) return report_error("plan", frame_status.error(), kExitFailure);
    auto st = viz::write_gif(images, 25, frames / "episode.gif");
    if (!st.ok()) return report_error("plan", st.error(), kExitFailure);
    std::printf("wrote %d frames and episode.gif to %s\n", static_cast<int>(images.size()),
                frames.string().c_str());
  }
  if (html) {
    view.title = fmt::format("{}  seed {}  trial {}  planner {}", *task, *seed, *trial,
                             planner.name());
    view.summary = fmt::format("outcome {}{}{}: {} planner calls, {} macros, {} primitive actions, "
                               "subgoal completion {:.2f}",
                               eval::outcome_name(r.outcome), r.detail.empty() ? "" : ": ",
                               r.detail, r.planner_calls, r.macros, r.primitive_actions,
                               r.subgoal_completion);
    view.header = fmt::format("instance {} ({} rejected)\ngoal {}", inst->seed, inst->rejected,
                              symbolic::format_goal(domain, *goal));
    const auto page = frames / "index.html";
    if (auto st = write_file_atomic(page, viz::episode_view_html(view)); !st.ok()) {
      return report_error("plan", st.error(), kExitFailure);
    }
    std::printf("wrote %s\n", page.string().c_str());
  }
  return kExitOk;
}

}  // namespace rpn::cli
