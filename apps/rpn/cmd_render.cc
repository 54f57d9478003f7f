// rpn render: draw one instance of a task (from its seed) as ASCII on stdout and, with --out, as
// a PNG. Works for any registered task through the Env seam (render_text / render_image); the
// grid part prints the goal, the expert's steps and the ASCII map (docs/decisions.md G-11).

#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "commands.h"
#include "flags.h"
#include "rpn/envs/expert.h"
#include "rpn/eval/episode_record.h"
#include "rpn/symbolic/goal_text.h"
#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "rpn/viz/raster.h"

namespace rpn::cli {

namespace {

std::string atoms_text(const symbolic::Domain& d, const std::vector<symbolic::Atom>& atoms) {
  std::string s;
  for (const auto& a : atoms) s += (s.empty() ? "" : " & ") + symbolic::format_atom(d, a);
  return s;
}

// "scene.png" -> "scene-crops.png" / "scene.gif".
std::string sibling(const std::string& out, const std::string& suffix, const std::string& ext) {
  const auto dot = out.rfind('.');
  const auto slash = out.rfind('/');
  const std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash))
                               ? out.substr(0, dot)
                               : out;
  return stem + suffix + ext;
}

}  // namespace

int cmd_render(const Context& ctx) {
  FlagParser parser(
      "render", "--task NAME [--seed S] [--out FILE.png] [--expert]",
      "Draw the instance that --seed gives for a task: the goal, the expert's\n"
      "intermediate steps and a text picture on stdout; with --out also an RGB PNG.\n"
      "--expert runs the expert first and draws the final state. For image-crop observations\n"
      "(kitchen) --out also writes OUT-crops.png, a contact sheet of the object crops,\n"
      "and --episode writes OUT.gif, the expert solving the task (one frame per action), and\n"
      "OUT-crops-final.png; the instance shown is the one animated.");
  parser.value("task", "a task from 'rpn list'")
      .value("seed", "instance seed (reset(seed))", "0")
      .value("out", "PNG file to write")
      .toggle("expert", "run the expert, then draw the final state")
      .toggle("episode", "with --out: an animated GIF of the expert's episode (OUT.gif)");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  auto task = flags->require("task");
  if (!task.ok()) return report_error("render", task.error());
  auto seed = flags->get_seed("seed");
  if (!seed.ok()) return report_error("render", seed.error());
  auto env = ctx.tasks.make(*task);
  if (!env.ok()) return report_error("render", env.error());
  envs::Env& e = **env;
  if (flags->has("episode") && !flags->has("out")) {
    return report_error("render", Error{"--episode needs --out"});
  }
  // --episode shows the instance it animates: the first expert-solvable one from --seed (the draw
  // rpn generate makes, D-4), which is the seed's own unless that one is unsolvable.
  uint64_t instance_seed = static_cast<uint64_t>(*seed);
  int redrawn = 0;
  if (flags->has("episode")) {
    auto inst = envs::draw_solvable(e, instance_seed, 100);
    if (!inst.ok()) return report_error("render", inst.error(), kExitFailure);
    instance_seed = inst->seed;
    redrawn = inst->rejected;
  }
  const envs::Problem& problem = e.reset(instance_seed);
  const symbolic::Domain& d = *e.domain();

  std::printf("task %s  seed %llu\n", task->c_str(), static_cast<unsigned long long>(*seed));
  if (redrawn > 0) {
    std::printf("instance seed %llu (%d unsolvable instance%s redrawn first)\n",
                static_cast<unsigned long long>(instance_seed), redrawn, redrawn == 1 ? "" : "s");
  }
  std::printf("goal: %s\n", atoms_text(d, problem.goal).c_str());
  for (size_t i = 0; i < problem.steps.size(); ++i) {
    std::printf("  step %zu: %s\n", i + 1, atoms_text(d, problem.steps[i]).c_str());
  }
  // The initial state's picture and crops; with --episode, frames before each primitive action
  // plus the final state, and the final crops.
  const bool crops = eval::is_crop_observation(e.observe());
  const Image crop_sheet = crops ? eval::contact_sheet(e.observe(), d) : Image();
  const Image initial = e.render_image();
  const std::string initial_text = e.render_text();
  std::vector<Image> frames;
  Image final_sheet;
  if (flags->has("episode")) {
    const envs::ExpertResult r =
        envs::run_expert(e, [&](int, int) { frames.push_back(e.render_image()); });
    frames.push_back(e.render_image());
    if (crops) final_sheet = eval::contact_sheet(e.observe(), d);
    std::printf("episode: %s, %d primitive actions, %d macros%s%s\n",
                envs::expert_status_name(r.status), r.primitive_actions, r.macros,
                r.ok() ? "" : ": ", r.reason.c_str());
    e.reset(instance_seed);
  }
  if (flags->has("expert")) {
    const envs::ExpertResult r = envs::run_expert(e);
    std::printf("expert: %s, %d primitive actions, %d macros%s%s\n",
                envs::expert_status_name(r.status), r.primitive_actions, r.macros,
                r.ok() ? "" : ": ", r.reason.c_str());
  }
  std::printf("%s", initial_text.c_str());
  if (flags->has("out")) {
    const std::string out = *flags->get("out");
    const Status st = viz::write_png(initial, out);
    if (!st.ok()) return report_error("render", st.error());  // a bad --out path: exit 2
    std::printf("wrote %s\n", out.c_str());
    const int64_t n = crops ? e.observe().shape[0] : 0;
    if (crops) {
      const std::string sheet = sibling(out, "-crops", ".png");
      const Status cs = viz::write_png(crop_sheet, sheet);
      if (!cs.ok()) return report_error("render", cs.error());
      std::printf("wrote %s (%lld object crops of the initial state)\n", sheet.c_str(),
                  static_cast<long long>(n));
    }
    if (!final_sheet.rgb.empty()) {
      const std::string sheet = sibling(out, "-crops-final", ".png");
      const Status cs = viz::write_png(final_sheet, sheet);
      if (!cs.ok()) return report_error("render", cs.error());
      std::printf("wrote %s (%lld object crops of the final state)\n", sheet.c_str(),
                  static_cast<long long>(n));
    }
    if (!frames.empty()) {
      const std::string gif = sibling(out, "", ".gif");
      const Status gs = viz::write_gif(frames, 40, gif);
      if (!gs.ok()) return report_error("render", gs.error());
      std::printf("wrote %s (%zu frames)\n", gif.c_str(), frames.size());
    }
  }
  return kExitOk;
}

}  // namespace rpn::cli
