#include "rpn/envs/kitchen/controller.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>
#include <string>

#include "rpn/base/check.h"
#include "rpn/base/rng.h"
#include "rpn/envs/kitchen/scene_sampler.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::kitchen {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kLift = 0.1;  // m: approach height and the hover after a pick
// Approach heights tried in order when the 0.1 m one is blocked (K-8; with teleport too, K-17).
constexpr double kPlannedLifts[] = {0.1, 0.2, 0.3};

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

size_t idx(ObjectId o) { return static_cast<size_t>(o.index); }
std::string oname(ObjectId o) { return std::string(object_info(o).name); }

// The body pose that puts its (yawed) AABB centre at `center`.
Pose pose_for_aabb_center(const CollisionWorld& w, ObjectId o, double yaw, const Vec3& center,
                          Aabb* local_out = nullptr) {
  const Aabb local = w.aabb_at(o, Pose{{0, 0, 0}, yaw});
  if (local_out != nullptr) *local_out = local;
  return Pose{center - local.center(), yaw};
}

// Top grasps of body `o` at its current pose, all at the top centre of its local AABB: first the
// reference's four, the gripper yawed by pi/2, 3pi/2, 0 and pi from the body (K-5), then six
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

// One macro's context: the fixed options and the mutable world, state and streams.
class Macro {
 public:
  Macro(const ControllerOptions& o, const BeforeActionHook& hook, CollisionWorld& w,
        KitchenState& s, MotionStreams& streams)
      : opt(o), hook(hook), w(w), st(s), streams(streams) {}
  MacroOutcome run(const symbolic::Goal& subgoal);

 private:
  MacroOutcome activate(ObjectId target, MacroOutcome out);
  MacroOutcome pick(ObjectId target, MacroOutcome out);
  MacroOutcome place(ObjectId target, ObjectId surface, MacroOutcome out);
  // With `target` at its current pose: it rests on no body but `surface` (on no body at all
  // without one: a held body) and no body rests on it.
  bool keeps_supports(ObjectId target, std::optional<ObjectId> surface) const;
  // With `target` at its current pose on `surface`: every graspable body whose top lies below
  // target's base and whose xy box overlaps target's (a body it overhangs; `surface` and the
  // bodies under it apart) keeps a free top grasp with a free approach above it. Moves the
  // gripper (the caller restores it).
  bool leaves_graspable(ObjectId target, ObjectId surface);
  std::string check_after_action() const;

  const ControllerOptions& opt;
  const BeforeActionHook& hook;
  CollisionWorld& w;
  KitchenState& st;
  MotionStreams& streams;
};

bool Macro::keeps_supports(ObjectId target, std::optional<ObjectId> surface) const {
  const Aabb t = w.aabb(target);
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectId o{i};
    if (o == target) continue;
    const Aabb b = w.aabb(o);
    if ((o != surface && on_rule(t, b)) || on_rule(b, t)) return false;
  }
  return true;
}

bool Macro::leaves_graspable(ObjectId target, ObjectId surface) {
  const Aabb t = w.aabb(target);
  // The surface and its supports, down to the table (each body has at most one support).
  std::array<bool, kNumObjects> below{};
  for (std::optional<ObjectId> sup = surface; sup && !below[idx(*sup)];) {
    below[idx(*sup)] = true;
    const size_t from = idx(*sup);
    sup.reset();
    for (int j = 0; j < kNumObjects; ++j) {
      if (st.on[from][static_cast<size_t>(j)]) sup = ObjectId{j};
    }
  }
  for (int i = 0; i < kNumObjects; ++i) {
    const ObjectId o{i};
    if (o == target || below[idx(o)] || !is_graspable(o) || (st.held && *st.held == o)) continue;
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

std::string Macro::check_after_action() const {
  if (!opt.fail_on_integrity) return "";
  const std::string v = st.integrity_violation();
  return v.empty() ? "" : "integrity check failed: " + v;
}

MacroOutcome Macro::run(const symbolic::Goal& subgoal) {
  const auto& d = *kitchen_domain();
  MacroOutcome out;
  auto bad = [&](std::string why) {
    out.status = MacroStatus::kBadGoal;
    out.detail = std::move(why);
    return out;
  };
  // A subgoal of 1 or 2 atoms with exactly one On or Activated atom.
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
  if (action_atom->predicate == kActivated) return activate(ObjectId{objs[0]}, out);
  const ObjectId a{objs[0]}, b{objs[1]};
  if (!st.held || *st.held != a) {
    out = pick(a, out);
    if (out.status != MacroStatus::kOk) return out;
  }
  return place(a, b, out);
}

MacroOutcome Macro::activate(ObjectId target, MacroOutcome out) {
  const auto cat = object_info(target).category;
  if ((cat != Category::kStove && cat != Category::kSink) || st.activated[idx(target)]) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = fmt::format("activate({}) is not applicable", oname(target));
    return out;
  }
  if (hook) hook(kActivate);
  st.activated[idx(target)] = true;
  update_predicates(w, st);
  ++out.primitive_actions;
  if (auto v = check_after_action(); !v.empty()) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = v;
  }
  return out;
}

MacroOutcome Macro::pick(ObjectId target, MacroOutcome out) {
  auto fail = [&](std::string why) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = std::move(why);
    return out;
  };
  // Applicability: graspable, nothing on it, the hand empty.
  if (!is_graspable(target)) return fail(fmt::format("pick({}): not graspable", oname(target)));
  if (st.held) return fail(fmt::format("pick({}): already holding {}", oname(target), oname(*st.held)));
  for (int i = 0; i < kNumObjects; ++i) {
    if (st.on[static_cast<size_t>(i)][idx(target)]) {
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
      if (lift_ok && !opt.teleport) {
        // Free motion to the approach pose, straight down to the grasp, then a planned lift
        // holding the body (it may have to slide out from under an overhanging neighbour).
        MotionQuery q = free_query;
        q.goal = approach;
        const auto plan = plan_motion(
            w, q, opt.planner,
            streams.next("kitchen-motion"));
        lift_ok = plan.ok();
        if (!lift_ok) why = std::string("free motion: ") + motion_status_name(plan.status);
        if (lift_ok &&
            !(lift_ok = segment_free(w, free_query, approach, grasp, opt.planner))) {
          why = "the way down is blocked";
        }
        if (lift_ok) {
          MotionQuery up{
              .start = grasp, .goal = approach, .held = target, .held_in_ee = in_ee, .ignore = {}};
          const auto lp = plan_motion(
              w, up, opt.planner,
              streams.next("kitchen-motion"));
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
    st.held = target;
    st.held_in_ee = in_ee;
    st.grasped[idx(target)] = true;
    update_predicates(w, st);
    ++out.primitive_actions;
    if (auto v = check_after_action(); !v.empty()) return fail(v);
    return out;
  }
  return fail(
      fmt::format("pick({}): no grasp of {} works (last: {})", oname(target), kNumGrasps, why));
}

MacroOutcome Macro::place(ObjectId target, ObjectId surface, MacroOutcome out) {
  auto fail = [&](std::string why) {
    out.status = MacroStatus::kControllerFailure;
    out.detail = std::move(why);
    return out;
  };
  RPN_CHECK(st.held && *st.held == target, "place({}) without holding it", oname(target));
  if (surface == target) return fail(fmt::format("place({0}, {0}): onto itself", oname(target)));
  const Pose held_start = w.pose(target);
  const Pose gripper_start = w.gripper();
  const Aabb surf = w.aabb(surface);
  const Vec3 sc = surf.center();
  Rng rng(streams.next("kitchen-place"));
  int planned = 0;
  // Rounds of 10 expanding rings x 10 samples about the surface's AABB centre (K-14).
  for (int round = 0; round < opt.placement_rounds; ++round) {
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
        // support relation; docs/decisions.md K-14) ...
        w.set_pose(target, pose);
        bool ok = !w.collides_with_any(target, {}) && keeps_supports(target, surface);
        // ... and the gripper holding it neither.
        const double ee_yaw = wrap(yaw - st.held_in_ee.yaw);
        const double c = std::cos(ee_yaw), s = std::sin(ee_yaw);
        const Vec3 off{c * st.held_in_ee.position.x - s * st.held_in_ee.position.y,
                       s * st.held_in_ee.position.x + c * st.held_in_ee.position.y,
                       st.held_in_ee.position.z};
        const Pose ee{pose.position - off, ee_yaw};
        Pose approach{ee.position + Vec3{0, 0, kLift}, ee_yaw};
        const MotionQuery empty_hand{
            .start = ee, .goal = approach, .held = {}, .held_in_ee = {}, .ignore = {target}};
        ok = ok && config_free(w, empty_hand, ee);
        // ... and it leaves every body it overhangs graspable (a pan on the stove whose handle
        // hangs over an ingredient on the table blocked all four grasps of it, K-15).
        ok = ok && leaves_graspable(target, surface);
        if (ok && !opt.teleport) {
          if (planned >= opt.planned_placements) {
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
                                .held_in_ee = st.held_in_ee,
                                .ignore = {}};
            const auto plan = plan_motion(w, holding, opt.planner,
                                          streams.next("kitchen-motion"));
            placed = plan.ok();
            MotionPlan down;
            if (placed) {
              holding.start = approach;
              holding.goal = ee;
              down = plan_motion(w, holding, opt.planner,
                                 streams.next("kitchen-motion"));
              placed = down.ok();
            }
            w.set_pose(target, pose);
            // The empty hand retreats straight up or, when that is blocked (a planned descent
            // that slid the body in beside the pot's load), back along the descent, as the
            // reference's place goes down holding and up empty on one path (K-16). The
            // hand alone is free wherever hand and body were; the path is checked anyway.
            placed = placed && (segment_free(w, empty_hand, ee, approach, opt.planner) ||
                                path_free(w, empty_hand, down.waypoints, opt.planner));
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
        st.held.reset();
        st.grasped[idx(target)] = false;
        update_predicates(w, st);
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

}  // namespace

MacroOutcome execute_macro(const ControllerOptions& options, const symbolic::Goal& subgoal,
                           const BeforeActionHook& before_action, CollisionWorld& world,
                           KitchenState& state, MotionStreams& streams) {
  return Macro(options, before_action, world, state, streams).run(subgoal);
}

}  // namespace rpn::envs::kitchen
