// The ground-truth oracle on the DoorKey D=2 and RoomGoal k-d-g problems of docs/decisions.md
// D-15 and G-15, with symbolic states written by hand: the planner's subgoal at every stage of the
// episode is the expert's next leaf.

#include "rpn/planning/ground_truth_oracle.h"

#include <gtest/gtest.h>

#include "rpn/planning/planner.h"
#include "rpn/symbolic/goal_text.h"
#include "support/scripted_oracle.h"

namespace rpn::planning {
namespace {

using symbolic::Atom;

class GroundTruthTest : public ::testing::Test {
 protected:
  Atom a(const char* t) { return testing::atom(*d_, t); }
  std::string text(const symbolic::Goal& g) {
    return g.empty() ? "(empty)" : symbolic::format_goal(*d_, g);
  }
  void set(const char* cell_text, bool v) {
    const Atom at = a(cell_text);
    state_[static_cast<size_t>(d_->cell(at.entity, at.predicate))] = v ? 1 : 0;
  }
  // Plans on the current hand-made state; returns "status subgoal".
  std::string plan() {
    auto o = std::make_unique<GroundTruthOracle>(d_);
    o->set(problem_, state_);
    auto p = RegressionPlanner::create(std::move(o), {});
    EXPECT_TRUE(p.ok());
    symbolic::Goal goal = *symbolic::Goal::make(*d_, problem_.goal);
    auto r = (*p)->plan_observed(goal);
    return std::string(plan_status_name(r.status)) + " " + text(r.subgoal);
  }

  symbolic::DomainPtr d_ = rpn::testing::doors_domain({"red", "green", "blue", "yellow"});
  symbolic::SymbolicState state_ = symbolic::SymbolicState(static_cast<size_t>(d_->num_cells()), 0);
  envs::Problem problem_;
};

TEST_F(GroundTruthTest, DoorKeyRedLockedBlueUnlocked) {
  // Steps: [Holding(key_red)], [Open(door_red), !Locked(door_red)], [Open(door_blue)], goal.
  problem_.goal = {a("Open(door_red)"), a("Open(door_blue)")};
  problem_.steps = {{a("Holding(key_red)")},
                    {a("Open(door_red)"), a("!Locked(door_red)")},
                    {a("Open(door_blue)")},
                    problem_.goal};
  problem_.dependencies = {{a("Open(door_red)"), a("!Locked(door_red)")},
                           {a("!Locked(door_red)"), a("Open(door_red)")}};
  set("Locked(door_red)", true);
  // 1. Nothing done: fetch the red key (depth 2).
  EXPECT_EQ(plan(), "subgoal Holding(key_red)");
  // 2. Holding the key: unlock-and-open the red door (depth 1 block).
  set("Holding(key_red)", true);
  EXPECT_EQ(plan(), "subgoal !Locked(door_red) & Open(door_red)");
  // 3. Red open, key consumed: open blue.
  set("Holding(key_red)", false);
  set("Missing(key_red)", true);
  set("Locked(door_red)", false);
  set("Open(door_red)", true);
  EXPECT_EQ(plan(), "subgoal Open(door_blue)");
  // 4. Done: All Sat.
  set("Open(door_blue)", true);
  EXPECT_EQ(plan(), "All Sat (empty)");
}

TEST_F(GroundTruthTest, OrderIsLowestEntityFirstNotTaskOrder) {
  // The task lists blue first; the planner works on red (lower entity index) first.
  problem_.goal = {a("Open(door_blue)"), a("Open(door_red)")};
  problem_.steps = {{a("Open(door_blue)")}, {a("Open(door_red)")}, problem_.goal};
  EXPECT_EQ(plan(), "subgoal Open(door_red)");
  set("Open(door_red)", true);
  EXPECT_EQ(plan(), "subgoal Open(door_blue)");
}

TEST_F(GroundTruthTest, DependenciesAreSameGroupOrListed) {
  problem_.goal = {a("Open(door_red)")};
  problem_.steps = {
      {a("Holding(key_red)")}, {a("Open(door_red)"), a("!Locked(door_red)")}, problem_.goal};
  GroundTruthOracle o(d_);
  o.set(problem_, state_);
  const std::vector<Atom> atoms = {a("!Locked(door_red)"), a("Open(door_red)"),
                                   a("Holding(key_red)")};
  std::vector<float> p(9);
  o.dependency(atoms, p);
  EXPECT_EQ(p, (std::vector<float>{0, 1, 0, 1, 0, 0, 0, 0, 0}));
  std::vector<float> s(3);
  set("Locked(door_red)", true);
  o.set(problem_, state_);
  o.satisfied(atoms, s);
  EXPECT_EQ(s, (std::vector<float>{0, 0, 0}));
}

TEST_F(GroundTruthTest, UnknownBlockHasNoPrecondition) {
  problem_.goal = {a("Open(door_red)")};
  problem_.steps = {problem_.goal};
  GroundTruthOracle o(d_);
  o.set(problem_, state_);
  auto r = o.regress(testing::goal(*d_, "Holding(key_blue)"));
  EXPECT_TRUE(r.precondition.empty());
  EXPECT_EQ(r.p_reachable, 0.0f);
}

}  // namespace
}  // namespace rpn::planning
