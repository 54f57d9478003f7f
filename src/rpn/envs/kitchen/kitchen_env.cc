#include "rpn/envs/kitchen/kitchen_env.h"

#include <fmt/format.h>

#include "rpn/base/check.h"
#include "rpn/base/rng.h"
#include "rpn/envs/kitchen/scene_sampler.h"

namespace rpn::envs::kitchen {

namespace {

const std::vector<std::string>& names() {
  static const std::vector<std::string> n = {"noop", "pick", "place", "activate"};
  return n;
}

}  // namespace

Status KitchenEnvOptions::validate() const {
  RPN_RETURN_IF_ERROR(task.validate());
  RPN_RETURN_IF_ERROR(controller.planner.validate());
  if (controller.placement_rounds < 1) return Error{"kitchen: placement_rounds must be >= 1"};
  if (controller.planned_placements < 1) return Error{"kitchen: planned_placements must be >= 1"};
  if (body_attempts < 1) return Error{"kitchen: body_attempts must be >= 1"};
  if (max_scene_draws < 1) return Error{"kitchen: max_scene_draws must be >= 1"};
  return ok_status();
}

KitchenEnv::KitchenEnv(KitchenEnvOptions options)
    : options_(std::move(options)), world_(std::make_unique<CollisionWorld>()) {
  info_.name = options_.task.name();
  info_.domain = "kitchen";
  info_.description =
      fmt::format("Kitchen 3D: cook {} ingredient(s) and serve them on {} dish slot(s)",
                  options_.task.ingredients, options_.task.dishes);
  info_.max_planner_calls = 10 * options_.task.ingredients;  // E-7
  info_.generator_version = kKitchenGeneratorVersion;
  meals_ = enumerate_meals(options_.task);
}

KitchenEnv::~KitchenEnv() = default;

Result<std::unique_ptr<KitchenEnv>> KitchenEnv::create(KitchenEnvOptions options) {
  RPN_RETURN_IF_ERROR(options.validate());
  std::unique_ptr<KitchenEnv> env(new KitchenEnv(std::move(options)));
  if (env->meals_.empty())
    return Error{fmt::format("kitchen task {} has no meals", env->info_.name)};
  env->reset_meal(0, {0, 1, 2}, 0);
  return env;
}

std::span<const std::string> KitchenEnv::action_names() const { return names(); }

const Problem& KitchenEnv::reset(uint64_t seed) {
  Rng rng(derive_seed(seed, "kitchen-task", 0));
  const int meal = static_cast<int>(rng.below(meals_.size()));
  const auto perm = rng.permutation(3);
  return reset_meal(meal, {perm[0], perm[1], perm[2]}, derive_seed(seed, "kitchen-scene", 0));
}

const Problem& KitchenEnv::reset_meal(int meal_index, const std::array<int, 3>& plates,
                                      uint64_t scene_seed) {
  RPN_CHECK(meal_index >= 0 && meal_index < num_meals(), "meal {} out of range (0..{})", meal_index,
            num_meals() - 1);
  meal_index_ = meal_index;
  plates_ = plates;
  problem_ = make_problem(meals_[static_cast<size_t>(meal_index)], plates);
  // Draw scenes until one places every body without collision and passes the integrity check
  // (K-4: rejected scenes are counted, never kept).
  scene_redraws_ = 0;
  for (int draw = 0;; ++draw) {
    RPN_CHECK(draw < options_.max_scene_draws, "kitchen: no valid scene in {} draws (seed {})",
              options_.max_scene_draws, scene_seed);
    Rng rng(derive_seed(scene_seed, "kitchen-scene-draw", static_cast<uint64_t>(draw)));
    state_.clear();
    streams_ = MotionStreams{.scene_seed = scene_seed, .queries = 0};
    if (sample_scene(*world_, options_.body_attempts, rng)) {
      update_predicates(*world_, state_);
      if (state_.integrity_violation().empty()) break;
    }
    ++scene_redraws_;
  }
  ++state_.version;
  return problem_;
}

void KitchenEnv::set_flag(ObjectId o, int predicate, bool value) {
  state_.set_flag(o, predicate, value);
  update_predicates(*world_, state_);
}

void KitchenEnv::set_pose(ObjectId o, const Pose& pose) {
  world_->set_pose(o, pose);
  update_predicates(*world_, state_);
}

symbolic::SymbolicState KitchenEnv::symbolic_state() const { return state_.symbolic(); }

MacroOutcome KitchenEnv::execute(const symbolic::Goal& subgoal, const BeforeActionHook& hook) {
  return execute_macro(options_.controller, subgoal, hook, *world_, state_, streams_);
}

// ---------------------------------------------------------------------------------------------
// Rendering

const Frame& KitchenEnv::frame() const {
  if (frame_ && frame_version_ == state_.version) return *frame_;
  if (!renderer_) {
    auto r = Renderer::create();
    RPN_CHECK(r.ok(), "kitchen renderer: {}", r.ok() ? "" : r.error().message);
    renderer_ = std::move(*r);
  }
  SceneView view;
  for (int i = 0; i < kNumObjects; ++i) {
    const auto u = static_cast<size_t>(i);
    view.poses[u] = world_->pose(ObjectId{i});
    view.looks[u].tint = state_.tint[u];
    view.looks[u].active = state_.activated[u];
  }
  frame_ = &renderer_->render(view);
  frame_version_ = state_.version;
  return *frame_;
}

void KitchenEnv::update_crops() const {
  const Frame& f = frame();
  if (crops_version_ == state_.version) return;
  boxes_ = boxes_from_ids(f.ids, kImageWidth, kImageHeight, kNumObjects);
  cropper_.crop(f.rgb, boxes_, crops_);
  crops_version_ = state_.version;
}

std::vector<Box> KitchenEnv::boxes() const {
  update_crops();
  return boxes_;
}

Observation KitchenEnv::observe() const {
  update_crops();
  Observation obs;
  obs.shape = {kNumObjects, kCropSize, kCropSize, 3};
  obs.data = crops_;
  return obs;
}

std::vector<NamedArray> KitchenEnv::extras() const {
  NamedArray boxes_arr{"boxes", {kNumObjects, 4}, {}};
  for (const auto& b : boxes()) {
    for (int v : b) boxes_arr.data.push_back(static_cast<float>(v));
  }
  NamedArray poses{"poses", {kNumObjects, 7}, {}};
  for (int i = 0; i < kNumObjects; ++i) {
    const Pose& p = world_->pose(ObjectId{i});
    const auto q = p.quaternion();
    for (double v : {p.position.x, p.position.y, p.position.z, q[0], q[1], q[2], q[3]}) {
      poses.data.push_back(static_cast<float>(v));
    }
  }
  return {std::move(boxes_arr), std::move(poses)};
}

Image KitchenEnv::render_image() const { return frame().rgb; }

std::string KitchenEnv::render_text() const {
  std::string out = fmt::format("{} meal {} plates ({}, {}, {})\n", info_.name, meal_index_,
                                plates_[0], plates_[1], plates_[2]);
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectId o{i};
    const Pose& p = world_->pose(o);
    out += fmt::format("  {:<9} ({:+.3f}, {:+.3f}, {:+.3f}) yaw {:+.2f}{}\n", object_info(o).name,
                       p.position.x, p.position.y, p.position.z, p.yaw, state_.facts(o));
  }
  return out;
}

}  // namespace rpn::envs::kitchen
