#include "rpn/envs/grid/grid_env.h"

#include <fmt/format.h>

#include <array>

#include "rpn/base/check.h"
#include "rpn/envs/grid/features.h"

namespace rpn::envs::grid {

Status GridEnvOptions::validate() const {
  RPN_RETURN_IF_ERROR(task.validate());
  if (render_cell_px < 8 || render_cell_px > 256) {
    return Error{fmt::format("grid env: render_cell_px {} outside [8, 256]", render_cell_px)};
  }
  const std::string want = task.layout == Layout::kDoorKey ? "doorkey" : "roomgoal";
  if (info.domain != want) {
    return Error{fmt::format("grid env: task '{}' has domain '{}', want '{}'", info.name,
                             info.domain, want)};
  }
  return ok_status();
}

Result<std::unique_ptr<GridEnv>> GridEnv::create(GridEnvOptions options) {
  RPN_RETURN_IF_ERROR(options.validate());
  return std::unique_ptr<GridEnv>(new GridEnv(std::move(options)));
}

GridEnv::GridEnv(GridEnvOptions options)
    : options_(std::move(options)), domain_(domain_for(options_.task.layout)) {
  instance_ = sample_instance(options_.task, 0);
}

const Problem& GridEnv::reset(uint64_t seed) {
  instance_ = sample_instance(options_.task, seed, task_seed_);
  return instance_.problem;
}

void GridEnv::set_state(GridWorld world, Problem problem) {
  const GridWorld ref = empty_world(options_.task.layout);
  RPN_CHECK(world.width() == ref.width() && world.height() == ref.height() &&
                world.num_objects() == domain_->num_objects(),
            "set_state: a {}x{} world with {} objects does not fit domain '{}'", world.width(),
            world.height(), world.num_objects(), domain_->name());
  instance_.world = std::move(world);
  instance_.problem = std::move(problem);
}

symbolic::SymbolicState GridEnv::symbolic_state() const {
  symbolic::SymbolicState s;
  grid::symbolic_state(instance_.world, &s);
  return s;
}

Observation GridEnv::observe() const {
  Observation obs;
  const int f = feature_width(options_.task.layout);
  obs.shape = {instance_.world.num_objects(), f};
  feature_rows(instance_.world, max_fov(options_.task.layout), &obs.data);
  return obs;
}

std::vector<NamedArray> GridEnv::extras() const {
  const GridWorld& w = instance_.world;
  const std::vector<uint8_t> enc = grid_encoding(w);
  NamedArray a;
  a.name = "grid_state";
  a.shape = {w.width(), w.height(), 3};
  a.data.assign(enc.begin(), enc.end());
  return {std::move(a)};
}

MacroOutcome GridEnv::execute(const symbolic::Goal& subgoal,
                              const BeforeActionHook& before_action) {
  MacroPlan plan = plan_macro(instance_.world, *domain_, subgoal, planner_);
  MacroOutcome out;
  out.status = plan.status;
  out.detail = std::move(plan.detail);
  if (plan.status != MacroStatus::kOk) return out;
  // Open loop: the whole list runs (E-7, no replanning).
  for (int a : plan.actions) {
    if (before_action) before_action(a);
    instance_.world.step(a);
    ++out.primitive_actions;
  }
  return out;
}

std::span<const std::string> GridEnv::action_names() const {
  static const std::array<std::string, kNumActions> kNames = {"left", "right",  "forward", "pickup",
                                                              "drop", "toggle", "done"};
  return kNames;
}

Image GridEnv::render_image() const { return render_rgb(instance_.world, options_.render_cell_px); }

Observation GridEnv::gym_reset(uint64_t seed) {
  reset(seed);
  return observe();
}

int GridEnv::max_steps() const {
  return options_.task.layout == Layout::kDoorKey ? 4 * kDoorKeySize * kDoorKeySize : 1000;
}

GymStep GridEnv::step(int action) {
  RPN_CHECK(action >= 0 && action < kNumActions, "action {} outside [0, {})", action, kNumActions);
  GymStep out;
  out.info.stuck = instance_.world.step(action).stuck;
  out.info.step_count = instance_.world.step_count();
  out.observation = observe();
  std::vector<symbolic::Atom> goal = instance_.problem.goal;
  auto g = symbolic::Goal::make(*domain_, std::move(goal));
  RPN_CHECK(g.ok(), "task goal: {}", g.error().message);
  out.terminated = holds(*g);
  out.truncated = out.info.step_count >= max_steps();
  return out;
}

}  // namespace rpn::envs::grid
