#include "rpn/eval/episode_record.h"

#include <fmt/format.h>

#include <memory>
#include <system_error>
#include <utility>
#include <vector>

#include "rpn/base/files.h"
#include "rpn/envs/expert.h"
#include "rpn/eval/evaluate.h"
#include "rpn/symbolic/goal_text.h"
#include "rpn/viz/episode_viewer.h"
#include "rpn/viz/gif.h"
#include "rpn/viz/png.h"
#include "rpn/viz/raster.h"

namespace rpn::eval {

namespace fs = std::filesystem;

bool is_crop_observation(const envs::Observation& obs) {
  return obs.shape.size() == 4 && obs.shape[3] == 3 && obs.shape[1] > 0 && obs.shape[2] > 0;
}

Image contact_sheet(const envs::Observation& obs, const symbolic::Domain& d,
                    const planning::PlanResult* plan) {
  std::vector<std::string> names;
  for (int i = 0; i < static_cast<int>(obs.shape[0]); ++i) names.push_back(d.object(i).name);
  const std::vector<viz::CropNote> notes = plan ? plan_crop_notes(d, *plan)
                                                : std::vector<viz::CropNote>();
  return viz::crop_sheet(obs.data.data(), static_cast<int>(obs.shape[0]),
                         static_cast<int>(obs.shape[1]), static_cast<int>(obs.shape[2]), names,
                         notes);
}

std::vector<viz::CropNote> plan_crop_notes(const symbolic::Domain& d,
                                           const planning::PlanResult& plan) {
  std::vector<viz::CropNote> notes(static_cast<size_t>(d.num_objects()));
  if (!plan.trace.empty()) {
    const planning::Serialization& s = plan.trace.front().serialization;
    for (size_t k = 0; k < s.atoms.size() && k < s.p_satisfied.size(); ++k) {
      const symbolic::Atom& a = s.atoms[k];
      const std::vector<symbolic::ObjectId> objects = d.entity_objects(a.entity);
      std::string line = (a.value ? "" : "!") + d.predicate(a.predicate).name;
      if (objects.size() == 2) line += " " + d.object(objects[1]).name;
      line += fmt::format(" {:.2f}", s.p_satisfied[k]);
      notes[static_cast<size_t>(objects.front())].lines.push_back(std::move(line));
    }
  }
  if (plan.status == planning::PlanStatus::kSubgoal && !plan.trace.empty()) {
    const float p = plan.trace.back().p_reachable;
    for (const symbolic::Atom& a : plan.subgoal.atoms()) {
      for (symbolic::ObjectId o : d.entity_objects(a.entity)) {
        viz::CropNote& note = notes[static_cast<size_t>(o)];
        if (!note.highlight) note.lines.push_back(fmt::format("subgoal p={:.2f}", p));
        note.highlight = true;
      }
    }
  }
  return notes;
}

Status RecordOptions::validate() const {
  if (trial < 0) return Error{fmt::format("trial {}: must be >= 0", trial)};
  if (max_planner_calls < 0) return Error{"max_planner_calls: must be >= 0"};
  if (max_expert_tries < 1) return Error{"max_expert_tries: must be >= 1"};
  if (max_frames < 0) return Error{"max_frames: must be >= 0"};
  if (html && dir.empty()) return Error{"an episode viewer needs a directory for its frames"};
  return ok_status();
}

namespace {

// Passes calls through and remembers the latest subgoal, so frames can be labelled with it.
class LabellingPlanner final : public planning::Planner {
 public:
  LabellingPlanner(planning::Planner& inner, bool keep_crops)
      : inner_(inner), keep_crops_(keep_crops) {}
  std::string_view name() const override { return inner_.name(); }
  planning::PlanResult plan(const envs::Env& env, const symbolic::Goal& goal) override {
    ++calls;
    envs::Observation obs;
    if (keep_crops_) obs = env.observe();  // what the planner sees, before it plans
    auto r = inner_.plan(env, goal);
    if (keep_crops_) {
      crops = is_crop_observation(obs) ? contact_sheet(obs, *env.domain(), &r) : Image();
    }
    label = r.status == planning::PlanStatus::kSubgoal
                ? symbolic::format_goal(*env.domain(), r.subgoal)
                : std::string(planning::plan_status_name(r.status));
    return r;
  }
  std::string label;
  int calls = 0;  // plan() calls so far
  Image crops;    // the object crops the latest call saw; empty for other observations

 private:
  planning::Planner& inner_;
  bool keep_crops_;
};

// The env's image with a white strip on top holding `text` (cut to fit).
Image labelled_frame(const envs::Env& env, const std::string& text) {
  const Image img = env.render_image();
  constexpr int kStrip = 12;
  Image out = viz::filled(img.width, img.height + kStrip, viz::kWhite);
  viz::blit(out, img, 0, kStrip);
  viz::draw_text(out, 2, 2, viz::fit_text(text, img.width - 4), viz::kBlack);
  return out;
}

}  // namespace

Result<EpisodeRecord> record_episode(envs::Env& env, planning::Planner& inner,
                                     const RecordOptions& o) {
  RPN_RETURN_IF_ERROR(o.validate());
  auto print = [&](const std::string& text) {
    if (o.print) o.print(text);
  };
  LabellingPlanner planner(inner, o.html);
  const std::string task = env.task().name;

  // The instance: the same draw as `rpn eval` trial T of seed S (draw_trial).
  auto inst = draw_trial(env, o.seed, static_cast<uint64_t>(o.trial), o.max_expert_tries);
  if (!inst.ok()) return inst.error();
  const auto& domain = *env.domain();
  auto goal = symbolic::Goal::make(domain, env.problem().goal);
  if (!goal.ok()) return goal.error();
  EpisodeRecord rec;
  rec.instance_seed = inst->seed;
  rec.rejected = inst->rejected;
  print(fmt::format("task {}  seed {}  trial {}  instance {} ({} rejected)  planner {}\n", task,
                    o.seed, o.trial, inst->seed, inst->rejected, planner.name()));
  print(fmt::format("goal {}\n{}\n", symbolic::format_goal(domain, *goal), env.render_text()));

  if (!o.dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.dir, ec);
    if (ec) return Error{fmt::format("{}: {}", o.dir.string(), ec.message())};
  }
  viz::EpisodeView view;
  std::vector<Image> images;
  Status frame_status;
  int last_call = -1;  // the call of the latest saved frame
  auto save_frame = [&](const std::string& label, bool final) {
    if (o.dir.empty() || !frame_status.ok()) return;
    const int call = planner.calls - 1;
    const bool budget = o.max_frames == 0 || rec.frames < o.max_frames;
    if (!budget && !final && call == last_call) return;
    last_call = call;
    Image img = labelled_frame(env, label);
    const std::string name = fmt::format("step_{:04d}.png", rec.frames++);
    frame_status = viz::write_png(img, o.dir / name);
    if (o.gif) images.push_back(std::move(img));
    view.frames.push_back({name, call, label});
  };

  EpisodeOptions eo;
  eo.max_planner_calls =
      o.max_planner_calls > 0 ? o.max_planner_calls : env.task().max_planner_calls;
  eo.before_action = [&](int) { save_frame(planner.label, false); };
  eo.on_decision = [&](const Decision& d) {
    const std::string trace = planning::format_plan(domain, d.plan);
    print(fmt::format("call {} ({:.3f} ms):\n{}", d.call, d.latency_ms, trace));
    std::string outcome;
    if (d.executed) {
      outcome = fmt::format("controller: {}, {} primitive actions{}{}",
                            macro_status_name(d.macro.status), d.macro.primitive_actions,
                            d.macro.detail.empty() ? "" : ": ", d.macro.detail);
      print("  " + outcome + "\n");
    } else {
      outcome = fmt::format("planner: {}", planning::plan_status_name(d.plan.status));
    }
    if (o.html) {
      viz::ViewCall c{fmt::format("call {} ({:.3f} ms)", d.call, d.latency_ms), trace, outcome, ""};
      if (!planner.crops.rgb.empty() && frame_status.ok()) {
        c.image = fmt::format("crops_{:03d}.png", d.call);
        frame_status = viz::write_png(planner.crops, o.dir / c.image);
      }
      view.calls.push_back(std::move(c));
    }
  };
  rec.result = run_episode(env, planner, eo);
  const EpisodeResult& r = rec.result;
  save_frame(std::string(outcome_name(r.outcome)), true);
  const std::string summary = fmt::format(
      "outcome {}{}{}: {} planner calls, {} macros, {} primitive actions, subgoal completion "
      "{:.2f}",
      outcome_name(r.outcome), r.detail.empty() ? "" : ": ", r.detail, r.planner_calls, r.macros,
      r.primitive_actions, r.subgoal_completion);
  print(
      fmt::format("{}\noutcome {}{}{}  planner calls {}  macros {}  primitive actions {}  "
                  "subgoal completion {:.2f}\n",
                  env.render_text(), outcome_name(r.outcome), r.detail.empty() ? "" : ": ",
                  r.detail, r.planner_calls, r.macros, r.primitive_actions, r.subgoal_completion));
  if (o.dir.empty()) return rec;
  if (!frame_status.ok()) return frame_status.error();
  if (o.gif) {
    RPN_RETURN_IF_ERROR(viz::write_gif(images, 25, o.dir / "episode.gif"));
    print(fmt::format("wrote {} frames and episode.gif to {}\n", rec.frames, o.dir.string()));
  } else {
    print(fmt::format("wrote {} frames to {}\n", rec.frames, o.dir.string()));
  }
  if (o.html) {
    view.title = !o.title.empty() ? o.title
                                  : fmt::format("{}  seed {}  trial {}  planner {}", task, o.seed,
                                                o.trial, planner.name());
    view.summary = summary;
    view.header = fmt::format("instance {} ({} rejected)\ngoal {}", inst->seed, inst->rejected,
                              symbolic::format_goal(domain, *goal));
    rec.page = o.dir / "index.html";
    RPN_RETURN_IF_ERROR(write_file_atomic(rec.page, viz::episode_view_html(view)));
    print(fmt::format("wrote {}\n", rec.page.string()));
  }
  return rec;
}

}  // namespace rpn::eval
