#include "rpn/envs/grid/controller.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "rpn/base/check.h"
#include "rpn/envs/grid/domains.h"

namespace rpn::envs::grid {

void PosePlanner::ensure(const GridWorld& world) {
  if (world.width() != width_ || world.height() != height_) {
    width_ = world.width();
    height_ = world.height();
    astar_.resize(width_ * height_ * 4);
    path_.reserve(static_cast<size_t>(width_ * height_ * 4));
  }
}

bool PosePlanner::plan_to(const GridWorld& world, Pose target, std::vector<int>* actions) {
  ensure(world);
  actions->clear();
  const int h4 = height_ * 4;
  const auto id = [h4](int x, int y, int d) { return x * h4 + y * 4 + d; };
  const int start = id(world.agent_x(), world.agent_y(), world.agent_dir());
  const int goal = id(target.x, target.y, target.dir);
  if (start == goal) return true;
  if (!world.in_bounds(target.x, target.y) || !world.can_stand(target.x, target.y)) return false;
  ++searches_;
  const auto successors = [&](int s, auto&& emit) {
    const int x = s / h4, y = (s / 4) % height_, d = s & 3;
    // Order: forward, turn right, turn left (G-4).
    const int fx = x + kDirDx[static_cast<size_t>(d)], fy = y + kDirDy[static_cast<size_t>(d)];
    if (world.in_bounds(fx, fy) && world.can_stand(fx, fy)) emit(id(fx, fy, d), 1.0);
    emit(id(x, y, (d + 1) & 3), 1.0);
    emit(id(x, y, (d + 3) & 3), 1.0);
  };
  const auto heuristic = [&](int s) {
    const int x = s / h4, y = (s / 4) % height_, d = s & 3;
    const double dx = x - target.x, dy = y - target.y;
    const int dd = std::abs(d - target.dir);
    return std::sqrt(dx * dx + dy * dy) + static_cast<double>(std::min(dd, 4 - dd));
  };
  if (astar_.search(start, goal, successors, heuristic, &path_) != graph::AStarStatus::kFound) {
    return false;
  }
  // Pose path -> actions: same dir -> forward, dir + 1 -> right, else left (G-4).
  for (size_t i = 1; i < path_.size(); ++i) {
    const int a = path_[i - 1] & 3, b = path_[i] & 3;
    actions->push_back(a == b ? kForward : (b == ((a + 1) & 3) ? kRight : kLeft));
  }
  return true;
}

bool PosePlanner::goto_cell(const GridWorld& world, int x, int y, GotoMode mode,
                            std::vector<int>* actions) {
  actions->clear();
  Pose candidates[4];
  int n = 0;
  if (mode == GotoMode::kFacing) {
    // East neighbour facing west, south facing north, west facing east, north facing south.
    static constexpr int kOff[4][3] = {{1, 0, 2}, {0, 1, 3}, {-1, 0, 0}, {0, -1, 1}};
    for (const auto& o : kOff) {
      const int cx = x + o[0], cy = y + o[1];
      if (world.in_bounds(cx, cy) && world.can_stand(cx, cy)) candidates[n++] = {cx, cy, o[2]};
    }
  } else {
    for (int d = 0; d < 4; ++d) candidates[n++] = {x, y, d};
  }
  const Pose agent{world.agent_x(), world.agent_y(), world.agent_dir()};
  bool found = false;
  for (int i = 0; i < n; ++i) {
    if (candidates[i] == agent) {
      actions->clear();
      return true;
    }
    if (!plan_to(world, candidates[i], &candidate_)) continue;
    if (!found || candidate_.size() < actions->size()) {
      actions->swap(candidate_);
      found = true;
    }
  }
  return found;
}

namespace {

bool is_door(const GridObject& o) { return o.type == kTypeDoor; }

MacroPlan bad_goal(std::string detail) { return {MacroStatus::kBadGoal, {}, std::move(detail)}; }

}  // namespace

MacroPlan plan_macro(const GridWorld& world, const symbolic::Domain& domain,
                     const symbolic::Goal& subgoal, PosePlanner& planner) {
  const auto& atoms = subgoal.atoms();
  const auto name = [&](const symbolic::Atom& a) { return domain.entity_name(a.entity); };

  // Validity checks, atom by atom; the first failure is Bad Goal.
  for (const auto& a : atoms) {
    if (a.entity < 0 || a.entity >= world.num_objects()) {
      return bad_goal(fmt::format("entity {} is not an object of this world", a.entity));
    }
    const GridObject& o = world.object(a.entity);
    if (a.predicate == kMissing) return bad_goal(fmt::format("a Missing atom on {}", name(a)));
    if (o.missing) return bad_goal(fmt::format("{} is missing (a used key)", name(a)));
    if ((a.predicate == kOpen && a.value) || (a.predicate == kLocked && !a.value)) {
      if (!is_door(o) || o.is_open) {
        return bad_goal(fmt::format("{} is not a closed door", name(a)));
      }
    }
    if (a.predicate == kHolding) {
      if (o.type != kTypeKey) return bad_goal(fmt::format("{} cannot be picked up", name(a)));
      if (world.carrying() >= 0) {
        return bad_goal(fmt::format("Holding({}) while the hand holds {}", name(a),
                                    domain.entity_name(world.carrying())));
      }
    }
    if (a.predicate == kOn && !(o.type == kTypeFloor || (is_door(o) && o.is_open))) {
      return bad_goal(fmt::format("{} cannot be stood on", name(a)));
    }
  }

  // An open-door goal: one Open atom (any value), every other atom !Locked of the same object.
  int open_index = -1;
  bool open_door_goal = false;
  for (size_t i = 0; i < atoms.size(); ++i) {
    if (atoms[i].predicate == kOpen) open_index = static_cast<int>(i);
  }
  if (open_index >= 0) {
    open_door_goal = true;
    for (size_t i = 0; i < atoms.size(); ++i) {
      if (static_cast<int>(i) == open_index) continue;
      const auto& a = atoms[i];
      if (!(a.predicate == kLocked && !a.value && a.entity == atoms[open_index].entity)) {
        open_door_goal = false;
      }
    }
  }

  // Dispatch.
  MacroPlan plan;
  const auto& first = atoms.empty() ? symbolic::Atom{} : atoms[0];
  if (atoms.size() == 1 && first.predicate == kOn && first.value) {
    const GridObject& o = world.object(first.entity);
    if (!planner.goto_cell(world, o.x, o.y, GotoMode::kOn, &plan.actions)) {
      return {MacroStatus::kControllerFailure,
              {},
              fmt::format("no pose on {} is reachable", name(first))};
    }
    return plan;
  }
  if (atoms.size() == 1 && first.predicate == kHolding && first.value) {
    const GridObject& o = world.object(first.entity);
    if (!planner.goto_cell(world, o.x, o.y, GotoMode::kFacing, &plan.actions)) {
      return {MacroStatus::kControllerFailure,
              {},
              fmt::format("no pose facing {} is reachable", name(first))};
    }
    plan.actions.push_back(kPickup);
    return plan;
  }
  if (open_door_goal) {
    const auto& a = atoms[static_cast<size_t>(open_index)];
    const GridObject& o = world.object(a.entity);
    if (o.x < 0) return bad_goal(fmt::format("{} is held, not on the grid", name(a)));
    if (!planner.goto_cell(world, o.x, o.y, GotoMode::kFacing, &plan.actions)) {
      return {MacroStatus::kControllerFailure,
              {},
              fmt::format("no pose facing {} is reachable", name(a))};
    }
    plan.actions.push_back(kToggle);
    return plan;
  }
  if (atoms.empty()) return bad_goal("empty subgoal");
  return bad_goal("the subgoal has no form the controller accepts");
}

}  // namespace rpn::envs::grid
