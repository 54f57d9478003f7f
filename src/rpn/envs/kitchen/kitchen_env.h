#pragma once
// KitchenEnv: Kitchen 3D behind the Env seam (env.h). A kinematic scene in a Bullet collision
// world, the symbolic rules of kitchen.md 2, pick / place / activate macros for a floating
// gripper with collision geometry (K3), EGL rendering and 24 x 24 crops (K4).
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
#include "rpn/base/rng.h"
#include "rpn/envs/env.h"
#include "rpn/envs/kitchen/crops.h"
#include "rpn/envs/kitchen/kitchen_rules.h"
#include "rpn/envs/kitchen/motion.h"
#include "rpn/envs/kitchen/objects.h"
#include "rpn/envs/kitchen/renderer.h"
#include "rpn/envs/kitchen/tasks.h"
#include "rpn/envs/kitchen/world.h"

namespace rpn::envs::kitchen {

struct KitchenEnvOptions {
  KitchenTaskSpec task;
  // Skip motion planning: grasp and placement poses are still collision-checked, paths are not
  // (dataset generation, K3). Evaluation plans every motion.
  bool teleport = false;
  MotionPlannerOptions planner;
  int placement_rounds = 100;  // rounds of 10 rings x 10 samples per place (kitchen.md 3.3, K-14)
  int planned_placements = 5;  // placement candidates tried with motion planning per place
  int body_attempts = 10;      // initial-scene tries per body (kitchen.md 1.3)
  int max_scene_draws = 200;   // scenes drawn per reset before giving up (an internal error)
  // A broken support relation (kitchen.md 2.3 integrity) after an action fails the macro as a
  // controller failure, so the expert's episode is redrawn (the reference's dataset rule).
  bool fail_on_integrity = true;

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

  // noop 0, pick 1, place 2, activate 3 (kitchen.md 2.3); noop is the end-of-sequence action.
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
  void set_teleport(bool teleport) override { options_.teleport = teleport; }
  bool on(ObjectId a, ObjectId b) const { return on_[idx(a)][idx(b)]; }
  bool flag(ObjectId o, int predicate) const;  // grasped / cooked / cleaned / activated
  std::optional<ObjectId> held() const { return held_; }
  // Empty when every body has at most one support; otherwise names the first violation.
  std::string integrity_violation() const;
  // The current frame (RGB + id pass) and boxes; rendered once per state.
  const Frame& frame() const;
  std::vector<Box> boxes() const;
  // Moves a body (tests: hand-made scenes); recomputes the predicates.
  void set_pose(ObjectId o, const Pose& pose);
  void set_flag(ObjectId o, int predicate, bool value);

 private:
  explicit KitchenEnv(KitchenEnvOptions options);
  static size_t idx(ObjectId o) { return static_cast<size_t>(o.index); }

  bool sample_scene(Rng& rng);
  bool place_randomly(ObjectId body, ObjectId surface, Rng& rng, bool region_on_table);
  void update_predicates();
  // With `target` at its current pose: it rests on no body but `surface` (on no body at all
  // without one: a held body) and no body rests on it.
  bool keeps_supports(ObjectId target, std::optional<ObjectId> surface) const;
  // With `target` at its current pose on `surface`: every graspable body whose top lies below
  // target's base and whose xy box overlaps target's (a body it overhangs; `surface` and the
  // bodies under it apart) keeps a free top grasp with a free approach above it. Moves the
  // gripper (the caller restores it).
  bool leaves_graspable(ObjectId target, ObjectId surface);
  void touch() { ++version_; }

  MacroOutcome do_pick(ObjectId target, const BeforeActionHook& hook, MacroOutcome out);
  MacroOutcome do_place(ObjectId target, ObjectId surface, const BeforeActionHook& hook,
                        MacroOutcome out);
  MacroOutcome do_activate(ObjectId target, const BeforeActionHook& hook, MacroOutcome out);
  std::string check_after_action() const;

  KitchenEnvOptions options_;
  TaskInfo info_;
  std::vector<Meal> meals_;
  std::unique_ptr<CollisionWorld> world_;
  Problem problem_;
  int meal_index_ = 0;
  std::array<int, 3> plates_{0, 1, 2};
  int scene_redraws_ = 0;
  uint64_t scene_seed_ = 0;
  int motion_queries_ = 0;  // per episode, seeds the planner's streams

  std::array<bool, kNumObjects> grasped_{}, cooked_{}, cleaned_{}, activated_{};
  std::array<BodyLook::Tint, kNumObjects> tint_{};
  std::array<std::array<bool, kNumObjects>, kNumObjects> on_{};
  std::optional<ObjectId> held_;
  Pose held_in_ee_;

  uint64_t version_ = 0;
  mutable std::unique_ptr<Renderer> renderer_;
  mutable const Frame* frame_ = nullptr;  // owned by renderer_
  mutable uint64_t frame_version_ = ~0ull;
  // Boxes and crops of the current frame, computed once per state.
  mutable std::vector<Box> boxes_;
  mutable std::vector<uint8_t> crops_;
  mutable Cropper cropper_;
  mutable uint64_t crops_version_ = ~0ull;
  void update_crops() const;
};

}  // namespace rpn::envs::kitchen
