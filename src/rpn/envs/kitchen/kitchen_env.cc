#include "rpn/envs/kitchen/kitchen_env.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rpn/base/check.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::kitchen {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kOnTolerance = 0.01;      // m: |base z - support top| (kitchen.md 2.2)
constexpr double kPlaceClearance = 0.001;  // m above the support's AABB top (1.3, 3.3)
constexpr double kLift = 0.1;              // m: approach height and the hover after a pick (3.3)
// Approach heights tried in order when the 0.1 m one is blocked (K-8; with teleport too, K-17).
constexpr double kPlannedLifts[] = {0.1, 0.2, 0.3};
constexpr int kPick = 1, kPlace = 2, kActivate = 3;

const std::vector<std::string>& names() {
  static const std::vector<std::string> n = {"noop", "pick", "place", "activate"};
  return n;
}

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

std::string oname(ObjectId o) { return std::string(object_info(o).name); }

// on(a, b) by the support rule (kitchen.md 2.2): a's base (AABB bottom centre) within 1 cm of
// b's AABB top, inside b's xy box.
bool on_rule(const Aabb& a, const Aabb& b) {
  const Vec3 c = a.center();
  return std::abs(a.lo.z - b.hi.z) < kOnTolerance && c.x >= b.lo.x && c.x <= b.hi.x &&
         c.y >= b.lo.y && c.y <= b.hi.y;
}

// The body pose that puts its (yawed) AABB centre at `center`.
Pose pose_for_aabb_center(const CollisionWorld& w, ObjectId o, double yaw, const Vec3& center,
                          Aabb* local_out = nullptr) {
  const Aabb local = w.aabb_at(o, Pose{{0, 0, 0}, yaw});
  if (local_out != nullptr) *local_out = local;
  return Pose{center - local.center(), yaw};
}

// Top grasps of body `o` at its current pose, all at the top centre of its local AABB: first the
// reference's four, the gripper yawed by pi/2, 3pi/2, 0 and pi from the body (3.3), then six
// more palm orientations so that every orientation 22.5 degrees apart is tried (the palm box is
// symmetric under a half turn, so the reference's four give two). A body standing close beside
// another, e.g. a fruit next to the pan on the stove, can leave room for the palm only at a
// yaw between the reference's (docs/decisions.md K-16).
constexpr size_t kNumGrasps = 10;
std::array<Pose, kNumGrasps> top_grasps(const CollisionWorld& w, ObjectId o) {
  const Pose body = w.pose(o);
  const Aabb local = w.aabb_at(o, Pose{});
  const Vec3 pos = body.apply(Vec3{local.center().x, local.center().y, local.hi.z});
  std::array<Pose, kNumGrasps> g;
  const double rz[kNumGrasps] = {kPi / 2,     3 * kPi / 2, 0.0,         kPi,         kPi / 4,
                                 3 * kPi / 4, kPi / 8,     3 * kPi / 8, 5 * kPi / 8, 7 * kPi / 8};
  for (size_t k = 0; k < kNumGrasps; ++k) g[k] = Pose{pos, wrap(body.yaw + rz[k])};
  return g;
}

}  // namespace

Status KitchenEnvOptions::validate() const {
  RPN_RETURN_IF_ERROR(task.validate());
  RPN_RETURN_IF_ERROR(planner.validate());
  if (placement_rounds < 1) return Error{"kitchen: placement_rounds must be >= 1"};
  if (planned_placements < 1) return Error{"kitchen: planned_placements must be >= 1"};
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
  info_.max_planner_calls = 10 * options_.task.ingredients;  // K7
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

// ---------------------------------------------------------------------------------------------
// Scene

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
  scene_seed_ = scene_seed;
  problem_ = make_problem(meals_[static_cast<size_t>(meal_index)], plates);
  // Draw scenes until one places every body without collision and passes the integrity check
  // (K5: rejected scenes are counted, never kept).
  scene_redraws_ = 0;
  for (int draw = 0;; ++draw) {
    RPN_CHECK(draw < options_.max_scene_draws, "kitchen: no valid scene in {} draws (seed {})",
              options_.max_scene_draws, scene_seed);
    Rng rng(derive_seed(scene_seed, "kitchen-scene-draw", static_cast<uint64_t>(draw)));
    grasped_ = {};
    cooked_ = {};
    cleaned_ = {};
    activated_ = {};
    tint_ = {};
    held_.reset();
    motion_queries_ = 0;
    if (sample_scene(rng)) {
      update_predicates();
      if (integrity_violation().empty()) break;
    }
    ++scene_redraws_;
  }
  touch();
  return problem_;
}

bool KitchenEnv::sample_scene(Rng& rng) {
  CollisionWorld& w = *world_;
  // Every body starts at the origin (unplaced bodies are obstacles, kitchen.md 1.3); the gripper
  // waits above the table.
  for (int i = 0; i < kNumObjects; ++i) w.set_pose(ObjectId{i}, Pose{});
  w.set_gripper(Pose{{0, 0, 0.7}, 0});
  // Fixed placements: AABB bottom on the table's AABB top.
  const double table_top = w.aabb(kTable).hi.z;
  const struct {
    ObjectId o;
    double x, y;
  } fixed[] = {{kStove, 0.70, 0.0},    {kSink, 0.0, -0.70},     {kServing1, -0.45, 0.60},
               {kServing2, 0.0, 0.60}, {kServing3, 0.45, 0.60}, {kTray, -0.60, -0.20}};
  for (const auto& f : fixed) {
    const Aabb local = w.aabb_at(f.o, Pose{});
    w.set_pose(f.o, Pose{{f.x, f.y, table_top - local.lo.z}, 0});
  }
  // Random placements in the reference order.
  const ObjectId on_table[] = {kCabbage, kTomato, kPumpkin, kPear,  kOrange,
                               kBanana,  kPlate0, kPlate1,  kPlate2};
  for (const auto o : on_table) {
    if (!place_randomly(o, kTable, rng, true)) return false;
  }
  for (const auto o : {kPot, kPan}) {
    if (!place_randomly(o, kTray, rng, false)) return false;
  }
  return true;
}

bool KitchenEnv::place_randomly(ObjectId body, ObjectId surface, Rng& rng, bool region_on_table) {
  CollisionWorld& w = *world_;
  const Aabb surf = w.aabb(surface);
  const Vec3 sc = surf.center();
  for (int attempt = 0; attempt < options_.body_attempts; ++attempt) {
    // Sample a yaw whose footprint fits the region (up to 50 yaws, kitchen.md 1.3).
    bool found = false;
    Pose pose;
    for (int yaw_try = 0; yaw_try < 50 && !found; ++yaw_try) {
      const double yaw = rng.uniform(-kPi, kPi);
      const Aabb local = w.aabb_at(body, Pose{{0, 0, 0}, yaw});
      const Vec3 ext = local.extent();
      double lo[2], hi[2];
      if (region_on_table) {  // region [-0.4, 0.4] x [-0.45, 0.45] about the table centre, 30 %
        lo[0] = sc.x - 0.4 + 0.3 * ext.x / 2;
        hi[0] = sc.x + 0.4 - 0.3 * ext.x / 2;
        lo[1] = sc.y - 0.45 + 0.3 * ext.y / 2;
        hi[1] = sc.y + 0.45 - 0.3 * ext.y / 2;
      } else {  // the surface's AABB shrunk by 60 % of the half extent
        lo[0] = surf.lo.x + 0.6 * ext.x / 2;
        hi[0] = surf.hi.x - 0.6 * ext.x / 2;
        lo[1] = surf.lo.y + 0.6 * ext.y / 2;
        hi[1] = surf.hi.y - 0.6 * ext.y / 2;
      }
      if (lo[0] > hi[0] || lo[1] > hi[1]) continue;
      const double x = rng.uniform(lo[0], hi[0]);
      const double y = rng.uniform(lo[1], hi[1]);
      const double z = surf.hi.z + ext.z / 2 + kPlaceClearance;
      pose = Pose{Vec3{x, y, z} - local.center(), yaw};
      found = true;
    }
    if (!found) return false;
    w.set_pose(body, pose);
    const ObjectId ignore[] = {surface};
    if (!w.collides_with_any(body, ignore)) return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Symbolic state (kitchen.md 2.2)

void KitchenEnv::update_predicates() {
  const CollisionWorld& w = *world_;
  std::array<Aabb, kNumObjects> box;
  for (int i = 0; i < kNumObjects; ++i) box[static_cast<size_t>(i)] = w.aabb(ObjectId{i});
  // 1. on(a, b) by the support rule.
  for (size_t a = 0; a < kNumObjects; ++a) {
    for (size_t b = 0; b < kNumObjects; ++b) on_[a][b] = a != b && on_rule(box[a], box[b]);
  }
  // 2. Cooking: on an active stove, cleaned veggies in the pot and cleaned fruits in the pan.
  if (activated_[idx(kStove)]) {
    for (const auto cw : {kPot, kPan}) {
      if (!on_[idx(cw)][idx(kStove)]) continue;
      for (int i = 0; i < kNumObjects; ++i) {
        const ObjectId ing{i};
        if (!is_ingredient(ing) || !on_[idx(ing)][idx(cw)]) continue;
        const bool right = (cw == kPan) == (object_info(ing).category == Category::kFruit);
        if (right && cleaned_[idx(ing)]) {
          cooked_[idx(ing)] = true;
          tint_[idx(ing)] = BodyLook::Tint::kCooked;
        }
      }
    }
  }
  // 3. Cleaning: every ingredient on an active sink.
  if (activated_[idx(kSink)]) {
    for (int i = 0; i < kNumObjects; ++i) {
      const ObjectId ing{i};
      if (is_ingredient(ing) && on_[idx(ing)][idx(kSink)]) {
        cleaned_[idx(ing)] = true;
        tint_[idx(ing)] = BodyLook::Tint::kCleaned;
      }
    }
  }
  // 4. Activation colours come from activated_ at render time.
  touch();
}

bool KitchenEnv::keeps_supports(ObjectId target, std::optional<ObjectId> surface) const {
  const CollisionWorld& w = *world_;
  const Aabb t = w.aabb(target);
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectId o{i};
    if (o == target) continue;
    const Aabb b = w.aabb(o);
    if ((o != surface && on_rule(t, b)) || on_rule(b, t)) return false;
  }
  return true;
}

bool KitchenEnv::leaves_graspable(ObjectId target, ObjectId surface) {
  CollisionWorld& w = *world_;
  const Aabb t = w.aabb(target);
  // The surface and its supports, down to the table (each body has at most one support).
  std::array<bool, kNumObjects> below{};
  for (std::optional<ObjectId> s = surface; s && !below[idx(*s)];) {
    below[idx(*s)] = true;
    const size_t from = idx(*s);
    s.reset();
    for (int j = 0; j < kNumObjects; ++j) {
      if (on_[from][static_cast<size_t>(j)]) s = ObjectId{j};
    }
  }
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectId o{i};
    if (o == target || below[idx(o)] || !is_graspable(o) || (held_ && *held_ == o)) continue;
    const Aabb b = w.aabb(o);
    const bool overhung = b.hi.z <= t.lo.z + kOnTolerance && b.lo.x < t.hi.x && b.hi.x > t.lo.x &&
                          b.lo.y < t.hi.y && b.hi.y > t.lo.y;
    if (!overhung) continue;
    const MotionQuery q{.start = {}, .goal = {}, .held = {}, .held_in_ee = {}, .ignore = {o}};
    bool free = false;
    for (const Pose& g : top_grasps(w, o)) {
      if (config_free(w, q, g) && config_free(w, q, Pose{g.position + Vec3{0, 0, kLift}, g.yaw})) {
        free = true;
        break;
      }
    }
    if (!free) return false;
  }
  return true;
}

std::string KitchenEnv::integrity_violation() const {
  for (int a = 0; a < kNumObjects; ++a) {
    int supports = 0, first = -1;
    for (int b = 0; b < kNumObjects; ++b) {
      if (!on_[static_cast<size_t>(a)][static_cast<size_t>(b)]) continue;
      if (++supports == 1) {
        first = b;
      } else {
        return fmt::format("{} is on both {} and {}", oname(ObjectId{a}), oname(ObjectId{first}),
                           oname(ObjectId{b}));
      }
    }
  }
  return "";
}

bool KitchenEnv::flag(ObjectId o, int predicate) const {
  switch (predicate) {
    case kGrasped:
      return grasped_[idx(o)];
    case kCooked:
      return cooked_[idx(o)];
    case kCleaned:
      return cleaned_[idx(o)];
    case kActivated:
      return activated_[idx(o)];
    default:
      RPN_CHECK(false, "flag: predicate {} is not unary", predicate);
  }
  return false;
}

void KitchenEnv::set_flag(ObjectId o, int predicate, bool value) {
  switch (predicate) {
    case kGrasped:
      grasped_[idx(o)] = value;
      break;
    case kCooked:
      cooked_[idx(o)] = value;
      if (value) tint_[idx(o)] = BodyLook::Tint::kCooked;
      break;
    case kCleaned:
      cleaned_[idx(o)] = value;
      if (value && !cooked_[idx(o)]) tint_[idx(o)] = BodyLook::Tint::kCleaned;
      break;
    case kActivated:
      activated_[idx(o)] = value;
      break;
    default:
      RPN_CHECK(false, "set_flag: predicate {} is not unary", predicate);
  }
  update_predicates();
}

void KitchenEnv::set_pose(ObjectId o, const Pose& pose) {
  world_->set_pose(o, pose);
  update_predicates();
}

symbolic::SymbolicState KitchenEnv::symbolic_state() const {
  const auto& d = *kitchen_domain();
  symbolic::SymbolicState s(static_cast<size_t>(d.num_cells()), 0);
  for (int i = 0; i < kNumObjects; ++i) {
    const auto e = d.unary_entity(i);
    s[static_cast<size_t>(d.cell(e, kGrasped))] = grasped_[static_cast<size_t>(i)];
    s[static_cast<size_t>(d.cell(e, kCooked))] = cooked_[static_cast<size_t>(i)];
    s[static_cast<size_t>(d.cell(e, kCleaned))] = cleaned_[static_cast<size_t>(i)];
    s[static_cast<size_t>(d.cell(e, kActivated))] = activated_[static_cast<size_t>(i)];
    for (int j = 0; j < kNumObjects; ++j) {
      s[static_cast<size_t>(d.cell(d.pair_entity(i, j), kOn))] =
          on_[static_cast<size_t>(i)][static_cast<size_t>(j)];
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Rendering

const Frame& KitchenEnv::frame() const {
  if (frame_ && frame_version_ == version_) return *frame_;
  if (!renderer_) {
    auto r = Renderer::create();
    RPN_CHECK(r.ok(), "kitchen renderer: {}", r.ok() ? "" : r.error().message);
    renderer_ = std::move(*r);
  }
  SceneView view;
  for (int i = 0; i < kNumObjects; ++i) {
    const auto u = static_cast<size_t>(i);
    view.poses[u] = world_->pose(ObjectId{i});
    view.looks[u].tint = tint_[u];
    view.looks[u].active = activated_[u];
  }
  frame_ = &renderer_->render(view);
  frame_version_ = version_;
  return *frame_;
}

void KitchenEnv::update_crops() const {
  const Frame& f = frame();
  if (crops_version_ == version_) return;
  boxes_ = boxes_from_ids(f.ids, kImageWidth, kImageHeight, kNumObjects);
  cropper_.crop(f.rgb, boxes_, crops_);
  crops_version_ = version_;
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
    std::string facts;
    for (int j = 0; j < kNumObjects; ++j) {
      if (on_[idx(o)][static_cast<size_t>(j)]) facts += " on " + oname(ObjectId{j});
    }
    if (grasped_[idx(o)]) facts += " grasped";
    if (cleaned_[idx(o)]) facts += " cleaned";
    if (cooked_[idx(o)]) facts += " cooked";
    if (activated_[idx(o)]) facts += " activated";
    out += fmt::format("  {:<9} ({:+.3f}, {:+.3f}, {:+.3f}) yaw {:+.2f}{}\n", oname(o),
                       p.position.x, p.position.y, p.position.z, p.yaw, facts);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Controllers (kitchen.md 3.2-3.4)

std::string KitchenEnv::check_after_action() const {
  if (!options_.fail_on_integrity) return "";
  const std::string v = integrity_violation();
  return v.empty() ? "" : "integrity check failed: " + v;
}

MacroOutcome KitchenEnv::execute(const symbolic::Goal& subgoal, const BeforeActionHook& hook) {
  const auto& d = *kitchen_domain();
  MacroOutcome out;
  auto bad = [&](std::string why) {
    out.status = MacroStatus::kBadGoal;
    out.detail = std::move(why);
    return out;
  };
  // A subgoal of 1 or 2 atoms with exactly one On or Activated atom (kitchen.md 3.2).
  if (subgoal.empty() || subgoal.size() > 2) {
    return bad(fmt::format("{} atoms (the controller takes 1 or 2)", subgoal.size()));
  }
  const symbolic::Atom* action_atom = nullptr;
  int count = 0;
  for (const auto& a : subgoal.atoms()) {
    if (a.predicate == kOn || a.predicate == kActivated) {
      action_atom = &a;
      ++count;
    }
  }
  if (count != 1)
    return bad(fmt::format("{} On/Activated atoms (the controller takes exactly one)", count));
  if (!action_atom->value) {
    return bad("a negated " + symbolic::format_atom(d, *action_atom) + " has no macro (K-6)");
  }
  const auto objs = d.entity_objects(action_atom->entity);
  if (action_atom->predicate == kActivated) return do_activate(ObjectId{objs[0]}, hook, out);
  const ObjectId a{objs[0]}, b{objs[1]};
  if (!held_ || *held_ != a) {
    out = do_pick(a, hook, out);
    if (out.status != MacroStatus::kOk) return out;
  }
  return do_place(a, b, hook, out);
}

MacroOutcome KitchenEnv::do_activate(ObjectId target, const BeforeActionHook& hook,
                                     MacroOutcome out) {
  const auto cat = object_info(target).category;
  if ((cat != Category::kStove && cat != Category::kSink) || activated_[idx(target)]) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = fmt::format("activate({}) is not applicable", oname(target));
    return out;
  }
  if (hook) hook(kActivate);
  activated_[idx(target)] = true;
  update_predicates();
  ++out.primitive_actions;
  if (auto v = check_after_action(); !v.empty()) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = v;
  }
  return out;
}

MacroOutcome KitchenEnv::do_pick(ObjectId target, const BeforeActionHook& hook, MacroOutcome out) {
  CollisionWorld& w = *world_;
  auto fail = [&](std::string why) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = std::move(why);
    return out;
  };
  // Applicability: graspable, nothing on it, the hand empty (kitchen.md 2.3).
  if (!is_graspable(target)) return fail(fmt::format("pick({}): not graspable", oname(target)));
  if (held_) return fail(fmt::format("pick({}): already holding {}", oname(target), oname(*held_)));
  for (int i = 0; i < kNumObjects; ++i) {
    if (on_[static_cast<size_t>(i)][idx(target)]) {
      return fail(fmt::format("pick({}): {} is on it", oname(target), oname(ObjectId{i})));
    }
  }
  // Top grasps at the top centre of the body's local AABB, four yaws in the reference's order.
  const Pose body = w.pose(target);
  const Pose saved_gripper = w.gripper();
  const MotionQuery free_query{
      .start = saved_gripper, .goal = {}, .held = {}, .held_in_ee = {}, .ignore = {target}};
  std::string why;  // the reason the last grasp failed
  // Teleport tries the same heights (K-17): only the motions are skipped, not the checks.
  const std::span<const double> lifts(kPlannedLifts);
  for (const Pose& grasp : top_grasps(w, target)) {
    const Vec3 grasp_pos = grasp.position;
    // The body in the end-effector frame.
    const double c = std::cos(-grasp.yaw), s = std::sin(-grasp.yaw);
    const Vec3 rel = body.position - grasp.position;
    const Pose in_ee{{c * rel.x - s * rel.y, s * rel.x + c * rel.y, rel.z},
                     wrap(body.yaw - grasp.yaw)};
    bool ok = config_free(w, free_query, grasp);
    if (!ok) why = "the gripper collides at the grasp";
    double lift = kLift;
    for (size_t li = 0; ok && li < lifts.size(); ++li) {
      lift = lifts[li];
      const Pose approach{grasp_pos + Vec3{0, 0, lift}, grasp.yaw};
      const Pose hover{body.position + Vec3{0, 0, lift}, body.yaw};
      bool lift_ok = config_free(w, free_query, approach);
      if (!lift_ok) why = "the gripper collides above it";
      if (lift_ok) {
        // The hover must keep the support relation as a placement does (K-14, K-15): the held
        // body rests on nothing and nothing rests on it (a plate lifted next to the stove can
        // bring its top under the base of a fruit overhanging the pan).
        w.set_pose(target, hover);
        lift_ok = keeps_supports(target, std::nullopt);
        w.set_pose(target, body);
        if (!lift_ok) why = "the hover would support a body";
      }
      if (lift_ok && !options_.teleport) {
        // Free motion to the approach pose, straight down to the grasp, then a planned lift
        // holding the body (it may have to slide out from under an overhanging neighbour).
        MotionQuery q = free_query;
        q.goal = approach;
        const auto plan = plan_motion(
            w, q, options_.planner,
            derive_seed(scene_seed_, "kitchen-motion", static_cast<uint64_t>(motion_queries_++)));
        lift_ok = plan.ok();
        if (!lift_ok) why = std::string("free motion: ") + motion_status_name(plan.status);
        if (lift_ok &&
            !(lift_ok = segment_free(w, free_query, approach, grasp, options_.planner))) {
          why = "the way down is blocked";
        }
        if (lift_ok) {
          MotionQuery up{
              .start = grasp, .goal = approach, .held = target, .held_in_ee = in_ee, .ignore = {}};
          const auto lp = plan_motion(
              w, up, options_.planner,
              derive_seed(scene_seed_, "kitchen-motion", static_cast<uint64_t>(motion_queries_++)));
          if (!(lift_ok = lp.ok())) why = std::string("lift: ") + motion_status_name(lp.status);
        }
        w.set_pose(target, body);
      }
      w.set_gripper(saved_gripper);
      if (lift_ok) break;
      if (li + 1 == lifts.size()) ok = false;
    }
    if (!ok) continue;
    const Pose approach{grasp_pos + Vec3{0, 0, lift}, grasp.yaw};
    // Execute: the body hovers `lift` above its old pose, attached to the gripper.
    if (hook) hook(kPick);
    w.set_gripper(approach);
    w.set_pose(target, Pose{body.position + Vec3{0, 0, lift}, body.yaw});
    held_ = target;
    held_in_ee_ = in_ee;
    grasped_[idx(target)] = true;
    update_predicates();
    ++out.primitive_actions;
    if (auto v = check_after_action(); !v.empty()) return fail(v);
    return out;
  }
  return fail(
      fmt::format("pick({}): no grasp of {} works (last: {})", oname(target), kNumGrasps, why));
}

MacroOutcome KitchenEnv::do_place(ObjectId target, ObjectId surface, const BeforeActionHook& hook,
                                  MacroOutcome out) {
  CollisionWorld& w = *world_;
  auto fail = [&](std::string why) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = std::move(why);
    return out;
  };
  RPN_CHECK(held_ && *held_ == target, "place({}) without holding it", oname(target));
  if (surface == target) return fail(fmt::format("place({0}, {0}): onto itself", oname(target)));
  const Pose held_start = w.pose(target);
  const Pose gripper_start = w.gripper();
  const Aabb surf = w.aabb(surface);
  const Vec3 sc = surf.center();
  Rng rng(derive_seed(scene_seed_, "kitchen-place", static_cast<uint64_t>(motion_queries_++)));
  int planned = 0;
  // Rounds of 10 expanding rings x 10 samples about the surface's AABB centre (3.3).
  for (int round = 0; round < options_.placement_rounds; ++round) {
    for (int ring = 1; ring <= 10; ++ring) {
      for (int k = 0; k < 10; ++k) {
        const double yaw = rng.uniform(-kPi, kPi);
        const Aabb local = w.aabb_at(target, Pose{{0, 0, 0}, yaw});
        const double hx = (surf.hi.x - surf.lo.x) * ring / 10.0 / 2;
        const double hy = (surf.hi.y - surf.lo.y) * ring / 10.0 / 2;
        const Vec3 center{rng.uniform(sc.x - hx, sc.x + hx), rng.uniform(sc.y - hy, sc.y + hy),
                          surf.hi.z + local.extent().z / 2 + kPlaceClearance};
        const Pose pose = pose_for_aabb_center(w, target, yaw, center);
        // The body must touch nothing (the surface included), rest on nothing but the surface
        // and have nothing resting on it (a body slid under another's overhang would break the
        // support relation, kitchen.md 2.3; docs/decisions.md K-14) ...
        w.set_pose(target, pose);
        bool ok = !w.collides_with_any(target, {}) && keeps_supports(target, surface);
        // ... and the gripper holding it neither.
        const double ee_yaw = wrap(yaw - held_in_ee_.yaw);
        const double c = std::cos(ee_yaw), s = std::sin(ee_yaw);
        const Vec3 off{c * held_in_ee_.position.x - s * held_in_ee_.position.y,
                       s * held_in_ee_.position.x + c * held_in_ee_.position.y,
                       held_in_ee_.position.z};
        const Pose ee{pose.position - off, ee_yaw};
        Pose approach{ee.position + Vec3{0, 0, kLift}, ee_yaw};
        const MotionQuery empty_hand{
            .start = ee, .goal = approach, .held = {}, .held_in_ee = {}, .ignore = {target}};
        ok = ok && config_free(w, empty_hand, ee);
        // ... and it leaves every body it overhangs graspable (a pan on the stove whose handle
        // hangs over an ingredient on the table blocked all four grasps of it, K-15).
        ok = ok && leaves_graspable(target, surface);
        if (ok && !options_.teleport) {
          if (planned >= options_.planned_placements) {
            w.set_pose(target, held_start);
            w.set_gripper(gripper_start);
            return fail(fmt::format("place({}, {}): no path to {} collision-free placements",
                                    oname(target), oname(surface), planned));
          }
          ++planned;
          // Holding motion to an approach pose above the placement, a planned descent, and a
          // straight retreat with the hand empty; higher approaches when one is blocked.
          bool placed = false;
          for (const double lift : kPlannedLifts) {
            approach = Pose{ee.position + Vec3{0, 0, lift}, ee_yaw};
            w.set_pose(target, held_start);
            MotionQuery holding{.start = gripper_start,
                                .goal = approach,
                                .held = target,
                                .held_in_ee = held_in_ee_,
                                .ignore = {}};
            const auto plan = plan_motion(w, holding, options_.planner,
                                          derive_seed(scene_seed_, "kitchen-motion",
                                                      static_cast<uint64_t>(motion_queries_++)));
            placed = plan.ok();
            MotionPlan down;
            if (placed) {
              holding.start = approach;
              holding.goal = ee;
              down = plan_motion(w, holding, options_.planner,
                                 derive_seed(scene_seed_, "kitchen-motion",
                                             static_cast<uint64_t>(motion_queries_++)));
              placed = down.ok();
            }
            w.set_pose(target, pose);
            // The empty hand retreats straight up or, when that is blocked (a planned descent
            // that slid the body in beside the pot's load), back along the descent, as the
            // reference's place goes down holding and up empty on one path (3.3, K-16). The
            // hand alone is free wherever hand and body were; the path is checked anyway.
            placed = placed && (segment_free(w, empty_hand, ee, approach, options_.planner) ||
                                path_free(w, empty_hand, down.waypoints, options_.planner));
            if (placed) break;
          }
          ok = placed;
          w.set_pose(target, pose);
        }
        w.set_gripper(gripper_start);
        if (!ok) continue;
        // Execute: the body rests at the sampled pose, the gripper retreats above it.
        w.set_pose(target, held_start);
        if (hook) hook(kPlace);
        w.set_pose(target, pose);
        w.set_gripper(approach);
        held_.reset();
        grasped_[idx(target)] = false;
        update_predicates();
        ++out.primitive_actions;
        if (auto v = check_after_action(); !v.empty()) return fail(v);
        return out;
      }
    }
  }
  w.set_pose(target, held_start);
  w.set_gripper(gripper_start);
  return fail(
      fmt::format("place({}, {}): no collision-free placement", oname(target), oname(surface)));
}

}  // namespace rpn::envs::kitchen
