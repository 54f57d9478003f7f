#pragma once
// KitchenEnv: Kitchen 3D behind the Env seam (env.h), a thin adapter over the kitchen's rooms:
// the fixed scene model (objects.h) and task (task_spec.h), the Bullet collision world holding
// the poses (collision_world.h), the mutable symbolic state and its rules (state.h), the scene
// sampler (scene_sampler.h), the pick / place / activate controller (controller.h), and EGL
// rendering with 24 x 24 crops (renderer.h, crops.h).
//
// Observation: (18 x 24 x 24 x 3) uint8 crops. Extras: "boxes" (18 x 4) (r1, c1, r2, c2) pixel
// boxes and "poses" (18 x 7) (x, y, z, qx, qy, qz, qw) body poses.

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/envs/kitchen/collision_world.h"
#include "rpn/envs/kitchen/controller.h"
#include "rpn/envs/kitchen/crops.h"
#include "rpn/envs/kitchen/kitchen_rules.h"
#include "rpn/envs/kitchen/objects.h"
#include "rpn/envs/kitchen/renderer.h"
#include "rpn/envs/kitchen/state.h"
#include "rpn/envs/kitchen/task_spec.h"

namespace rpn::envs::kitchen {

struct KitchenEnvOptions {
  KitchenTaskSpec task;
  // Teleport (dataset generation: grasp and placement poses are still collision-checked, paths
  // are not; evaluation plans every motion), the motion planner and the placement budgets. A
  // broken support relation after an action fails the macro as a controller failure, so the
  // expert's episode is redrawn (the reference's dataset rule).
  ControllerOptions controller;
  int body_attempts = 10;      // initial-scene tries per body
  int max_scene_draws = 200;   // scenes drawn per reset before giving up (an internal error)

  Status validate() const;
};

// TaskInfo::generator_version of every kitchen task (D-14): 1 through K-15, 2 from the grasp,
// retreat and teleport-lift changes K-16 / K-17.
inline constexpr int kKitchenGeneratorVersion = 2;

class KitchenEnv final : public Env {
 public:
  static Result<std::unique_ptr<KitchenEnv>> create(KitchenEnvOptions options);
  ~KitchenEnv() override;

  const TaskInfo& task() const override { return info_; }
  const symbolic::DomainPtr& domain() const override { return kitchen_domain(); }

  // Draws the meal (uniform over the task's meals), the plate order and the scene from `seed`.
  const Problem& reset(uint64_t seed) override;
  const Problem& problem() const override { return problem_; }

  symbolic::SymbolicState symbolic_state() const override;  // (342 x 5)
  Observation observe() const override;                     // (18 x 24 x 24 x 3) uint8
  std::vector<NamedArray> extras() const override;          // "boxes", "poses"

  MacroOutcome execute(const symbolic::Goal& subgoal,
                       const BeforeActionHook& before_action = {}) override;

  // noop 0, pick 1, place 2, activate 3 (controller.h); noop is the end-of-sequence action.
  std::span<const std::string> action_names() const override;
  int done_action() const override { return 0; }

  // The kitchen's own dependency / precondition / reachability rules for the ground-truth
  // oracle (kitchen_rules.h).
  const OracleRules* oracle_rules() const override { return &kitchen_oracle_rules(); }

  std::string render_text() const override;
  Image render_image() const override;

  // Kitchen specifics (tests, tools).
  const Problem& reset_meal(int meal_index, const std::array<int, 3>& plates, uint64_t scene_seed);
  int num_meals() const { return static_cast<int>(meals_.size()); }
  int meal_index() const { return meal_index_; }
  const std::array<int, 3>& plates() const { return plates_; }
  int scene_redraws() const { return scene_redraws_; }  // scenes rejected in the last reset
  const CollisionWorld& world() const { return *world_; }
  const KitchenEnvOptions& options() const { return options_; }
  void set_teleport(bool teleport) override { options_.controller.teleport = teleport; }
  const KitchenState& state() const { return state_; }
  bool on(ObjectId a, ObjectId b) const { return state_.on[idx(a)][idx(b)]; }
  // grasped / cooked / cleaned / activated
  bool flag(ObjectId o, int predicate) const { return state_.flag(o, predicate); }
  std::optional<ObjectId> held() const { return state_.held; }
  // Empty when every body has at most one support; otherwise names the first violation.
  std::string integrity_violation() const { return state_.integrity_violation(); }
  // The current frame (RGB + id pass) and boxes; rendered once per state.
  const Frame& frame() const;
  std::vector<Box> boxes() const;
  // Moves a body (tests: hand-made scenes); recomputes the predicates.
  void set_pose(ObjectId o, const Pose& pose);
  void set_flag(ObjectId o, int predicate, bool value);

 private:
  explicit KitchenEnv(KitchenEnvOptions options);
  static size_t idx(ObjectId o) { return static_cast<size_t>(o.index); }
  void update_crops() const;

  KitchenEnvOptions options_;
  TaskInfo info_;
  std::vector<Meal> meals_;
  std::unique_ptr<CollisionWorld> world_;
  Problem problem_;
  int meal_index_ = 0;
  std::array<int, 3> plates_{0, 1, 2};
  int scene_redraws_ = 0;
  MotionStreams streams_;  // seeded by the scene seed at every reset
  KitchenState state_;

  mutable std::unique_ptr<Renderer> renderer_;
  mutable const Frame* frame_ = nullptr;  // owned by renderer_
  mutable uint64_t frame_version_ = ~0ull;
  // Boxes and crops of the current frame, computed once per state.
  mutable std::vector<Box> boxes_;
  mutable std::vector<uint8_t> crops_;
  mutable Cropper cropper_;
  mutable uint64_t crops_version_ = ~0ull;
};

}  // namespace rpn::envs::kitchen
