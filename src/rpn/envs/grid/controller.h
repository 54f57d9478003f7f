#pragma once
// Low-level controllers of the grid (docs/decisions.md G-4, G-5, G-17): A* over poses, goto(cell,
// facing | on), and the macro controller that turns one subgoal into a primitive action list (open
// loop).

#include <string>
#include <vector>

#include "rpn/envs/env.h"
#include "rpn/envs/grid/world.h"
#include "rpn/graph/astar.h"
#include "rpn/symbolic/goal.h"

namespace rpn::envs::grid {

struct Pose {
  int x = 0, y = 0, dir = 0;
  bool operator==(const Pose&) const = default;
};

enum class GotoMode : uint8_t {
  kFacing,  // stand on a free neighbour of the cell, facing it
  kOn,      // stand on the cell itself, any direction
};

// Shortest primitive plans over poses. Owns its search storage (reused; no allocation per call
// after warm-up). Pose index = x * H * 4 + y * 4 + dir.
class PosePlanner {
 public:
  PosePlanner() = default;

  // A* from the agent's pose to `target` (G-4): successors forward, right, left; a pose is
  // usable when its cell can be stood on; unit costs; heuristic Euclidean cell distance + cyclic
  // direction difference; tie-break of graph/astar.h. Appends nothing and returns false when the
  // target is unreachable (or the 10000-expansion cap is hit). On success *actions holds the
  // actions (kLeft / kRight / kForward), empty when already there.
  bool plan_to(const GridWorld& world, Pose target, std::vector<int>* actions);

  // goto (G-5): candidates in order (facing: east neighbour facing west, south facing
  // north, west facing east, north facing south, only neighbours that can be stood on; on: the
  // cell with dir 0..3); the strictly shortest plan wins, the first candidate on ties; a candidate
  // equal to the agent's pose gives the empty plan at once. False when no candidate is reachable.
  bool goto_cell(const GridWorld& world, int x, int y, GotoMode mode, std::vector<int>* actions);

  int searches() const { return searches_; }

 private:
  void ensure(const GridWorld& world);
  graph::AStar astar_;
  int width_ = 0, height_ = 0;
  std::vector<int> path_;       // pose ids of the last search
  std::vector<int> candidate_;  // actions of the candidate being tried
  int searches_ = 0;
};

// The controller's answer for one subgoal.
struct MacroPlan {
  MacroStatus status = MacroStatus::kOk;
  std::vector<int> actions;  // primitive actions to execute, in order (kOk only)
  std::string detail;        // why, for failures
};

// goal_to_macro (G-17, G-7): validity checks per atom in canonical order (a Missing atom,
// a missing object, Open(True)/Locked(False) on something other than a closed door, Holding on a
// non-key or with a full hand, On on something that cannot be stood on -> kBadGoal); recognition
// of an open-door goal (an Open atom of any value plus only !Locked of the same object); dispatch:
// On(x)=True -> goto on; Holding(k)=True -> goto facing + pickup; open-door -> goto facing +
// toggle; anything else -> kBadGoal. No reachable candidate pose -> kControllerFailure.
MacroPlan plan_macro(const GridWorld& world, const symbolic::Domain& domain,
                     const symbolic::Goal& subgoal, PosePlanner& planner);

}  // namespace rpn::envs::grid
