#pragma once
// One evaluation trial replayed and recorded: the instance `rpn eval --seed S` runs as trial T,
// the planner's every decision (regression trace, subgoal, the controller's outcome), and
// optionally the frames (one PNG per primitive action, with the current subgoal in a strip on
// top), episode.gif and an episode viewer page (viz/episode_viewer.h). `rpn plan` and the
// example episodes of `rpn reproduce` (reproduce/episodes.h) are this call.
//
//   eval::RecordOptions o{.seed = 0, .trial = 3, .dir = "viewer", .html = true};
//   auto rec = eval::record_episode(env, planner, o);  // rec->result.outcome, viewer/index.html

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "rpn/base/image.h"
#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/eval/episode.h"
#include "rpn/planning/planner.h"
#include "rpn/symbolic/domain.h"
#include "rpn/viz/raster.h"

namespace rpn::eval {

struct RecordOptions {
  uint64_t seed = 0;            // evaluation seed
  int64_t trial = 0;            // trial within the seed, >= 0
  int max_planner_calls = 0;    // 0: the task's limit (as rpn eval)
  int max_expert_tries = 1000;  // instances drawn before giving up (as rpn eval's default)
  std::filesystem::path dir;    // frames step_NNNN.png (and episode.gif); empty: no frames
  bool gif = true;              // episode.gif of all frames (needs dir)
  bool html = false;            // dir/index.html, a viewer, plus crops_NNN.png per kitchen call
  // 0: a frame before every primitive action. Otherwise, once this many are saved only the first
  // frame of each planner call (and the final one) is, so a long failure stays small.
  int max_frames = 0;
  std::string title;  // the viewer's title; empty: "<task>  seed S  trial T  planner P"
  // The text `rpn plan` prints (instance, goal, every call's trace and outcome, the result), in
  // pieces as they happen; null: nothing.
  std::function<void(const std::string&)> print;
  Status validate() const;
};

struct EpisodeRecord {
  EpisodeResult result;
  uint64_t instance_seed = 0;  // the expert-solvable instance drawn (D-4)
  int rejected = 0;            // instances rejected before it
  int frames = 0;              // PNGs written
  std::filesystem::path page;  // dir/index.html (html only)
};

// Draws the trial's instance into `env` and runs `planner` on it. Errors: invalid options, no
// solvable instance within max_expert_tries, an I/O error writing the frames or the page.
Result<EpisodeRecord> record_episode(envs::Env& env, planning::Planner& planner,
                                     const RecordOptions& options);

// Image-crop observations (kitchen: N x 24 x 24 x 3) as a contact sheet: the crops x4 under
// their objects' names, 6 columns (rpn render, rpn plan --html). With a plan, each crop also
// shows the planner's predictions about it (plan_crop_notes).
bool is_crop_observation(const envs::Observation& obs);
Image contact_sheet(const envs::Observation& obs, const symbolic::Domain& domain,
                    const planning::PlanResult* plan = nullptr);

// Per object (N notes): the task goal's atoms whose entity starts with that object, each with
// the satisfied head's p (depth 0 of the plan: "Cooked 0.99", "On plate_1 0.02"), and a frame
// plus "subgoal p=.." (p(reachable) of the chosen block) on the objects of the returned subgoal.
std::vector<viz::CropNote> plan_crop_notes(const symbolic::Domain& domain,
                                           const planning::PlanResult& plan);

}  // namespace rpn::eval
