#pragma once
// GridEnv: the DoorKey and RoomGoal tasks behind the Env seam (env.h), plus a Gymnasium-shaped
// primitive interface (gym_reset / step) for driving the world one action at a time.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/envs/grid/controller.h"
#include "rpn/envs/grid/domains.h"
#include "rpn/envs/grid/features.h"
#include "rpn/envs/grid/instance.h"
#include "rpn/envs/grid/world.h"

namespace rpn::envs::grid {

struct GridEnvOptions {
  TaskInfo info;            // name, domain ("doorkey" / "roomgoal"), description, planner limit
  GridTaskOptions task;     // layout, D, RoomGoal variant, distractor policy
  int render_cell_px = 24;  // render_image() pixels per cell, >= 8

  Status validate() const;
};

// Gymnasium-style step result. `terminated` = the task's final goal holds; `truncated` = the
// env's nominal step limit (DoorKey 4*11*11 = 484, RoomGoal 1000) is reached. The experiments never
// read either (G-13, G-10); they are for external drivers.
struct GymInfo {
  bool stuck = false;  // the fork's stuck flag (G-13)
  int step_count = 0;
};
struct GymStep {
  Observation observation;
  bool terminated = false;
  bool truncated = false;
  GymInfo info;
};

class GridEnv final : public Env {
 public:
  static Result<std::unique_ptr<GridEnv>> create(GridEnvOptions options);

  const TaskInfo& task() const override { return options_.info; }
  const symbolic::DomainPtr& domain() const override { return domain_; }

  const Problem& reset(uint64_t seed) override;
  Status set_freeze_distractors(bool freeze) override {
    options_.task.freeze_distractors = freeze;
    return ok_status();
  }
  Status set_task_seed(std::optional<uint64_t> task_seed) override {
    task_seed_ = task_seed;
    return ok_status();
  }
  const Problem& problem() const override { return instance_.problem; }

  symbolic::SymbolicState symbolic_state() const override;  // (N x 5)
  Observation observe() const override;                     // (N x F) uint8 0/1
  // "grid_state": (W x H x 3) minigrid encoding (G-9).
  std::vector<NamedArray> extras() const override;

  MacroOutcome execute(const symbolic::Goal& subgoal,
                       const BeforeActionHook& before_action = {}) override;

  std::span<const std::string> action_names() const override;
  int done_action() const override { return kDone; }

  std::string render_text() const override { return render_ascii(instance_.world); }
  Image render_image() const override;

  // Gymnasium-shaped primitive interface. Actions: left 0, right 1, forward 2, pickup 3, drop 4,
  // toggle 5, done 6.
  Observation gym_reset(uint64_t seed);
  GymStep step(int action);
  int max_steps() const;

  // The current world and instance (tests, tools), and a hand-made state: replaces the world and
  // problem (the world must belong to this layout: same size and object list).
  const GridWorld& world() const { return instance_.world; }
  const Instance& instance() const { return instance_; }
  void set_state(GridWorld world, Problem problem);
  const GridEnvOptions& options() const { return options_; }

 private:
  explicit GridEnv(GridEnvOptions options);
  GridEnvOptions options_;
  symbolic::DomainPtr domain_;
  Instance instance_;
  std::optional<uint64_t> task_seed_;  // set_task_seed: tasks x episodes
  PosePlanner planner_;
};

}  // namespace rpn::envs::grid
