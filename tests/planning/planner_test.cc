// Regression planning (docs/decisions.md E-17) on a hand-made oracle: every exit of the loop.

#include "rpn/planning/planner.h"

#include <gtest/gtest.h>

#include "rpn/symbolic/goal_text.h"
#include "support/scripted_oracle.h"

namespace rpn::planning {
namespace {

using testing::ScriptedOracle;

class PlannerTest : public ::testing::Test {
 protected:
  void SetUp() override { make_planner({}); }
  // planner_ of `config` over a fresh scripted oracle o_ (whose tables the test fills).
  void make_planner(const RegressionPlanner::Config& config) {
    auto o = std::make_unique<ScriptedOracle>(d_);
    auto* raw = o.get();
    auto p = RegressionPlanner::create(std::move(o), config);
    ASSERT_TRUE(p.ok());
    o_ = raw;
    planner_ = std::move(*p);
  }
  std::string text(const symbolic::Goal& g) { return symbolic::format_goal(*d_, g); }
  symbolic::Goal g(const char* t) { return testing::goal(*d_, t); }

  symbolic::DomainPtr d_ = rpn::testing::doors_domain({"red", "green", "blue", "yellow"});
  ScriptedOracle* o_ = nullptr;
  std::unique_ptr<RegressionPlanner> planner_;
};

TEST_F(PlannerTest, ReachableFocusIsTheSubgoal) {
  o_->set_rule("Open(door_red)", "Holding(key_red)", 0.7f);
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kSubgoal);
  EXPECT_EQ(text(r.subgoal), "Open(door_red)");  // the block itself, not its precondition
  ASSERT_EQ(r.trace.size(), 1u);
  EXPECT_TRUE(r.trace[0].reachable);
  EXPECT_FLOAT_EQ(r.trace[0].p_reachable, 0.7f);
}

TEST_F(PlannerTest, LockedDoorRegressesTwice) {
  // The DoorKey chain of D-15's example: Open(d) -> {Open(d), !Locked(d)} -> Holding(key).
  o_->set_mutual("Open(door_red)", "!Locked(door_red)");
  o_->set_rule("Open(door_red)", "Open(door_red) & !Locked(door_red)", 0.1f);
  o_->set_rule("Open(door_red) & !Locked(door_red)", "Holding(key_red)", 0.2f);
  o_->set_rule("Holding(key_red)", nullptr, 0.95f);
  auto r = planner_->plan_observed(g("Open(door_red) & Open(door_blue)"));
  ASSERT_EQ(r.status, PlanStatus::kSubgoal);
  EXPECT_EQ(text(r.subgoal), "Holding(key_red)");
  ASSERT_EQ(r.trace.size(), 3u);
  EXPECT_EQ(text(r.trace[0].focus), "Open(door_red)");
  EXPECT_EQ(text(r.trace[1].goal), "!Locked(door_red) & Open(door_red)");
  EXPECT_EQ(text(r.trace[1].focus), "!Locked(door_red) & Open(door_red)");
  EXPECT_EQ(text(r.trace[2].goal), "Holding(key_red)");
  EXPECT_EQ(r.trace[2].depth, 2);
  const auto printed = format_plan(*d_, r);
  EXPECT_NE(printed.find("depth 2: goal Holding(key_red)"), std::string::npos) << printed;
  EXPECT_NE(printed.find("result: subgoal Holding(key_red)"), std::string::npos) << printed;
}

TEST_F(PlannerTest, AllSatWhenEverythingIsSatisfied) {
  o_->set_sat("Open(door_red)");
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kAllSat);
  EXPECT_EQ(r.detail, "all satisfied");
  EXPECT_TRUE(r.subgoal.empty());
}

TEST_F(PlannerTest, AllSatAtDepthOneFromACycleKeepsTheCause) {
  o_->set_dep("Holding(key_red)", "Holding(key_blue)");
  o_->set_dep("Holding(key_blue)", "Holding(key_green)");
  o_->set_dep("Holding(key_green)", "Holding(key_red)");
  o_->set_rule("Open(door_red)", "Holding(key_red) & Holding(key_blue) & Holding(key_green)", 0.0f);
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kAllSat);
  EXPECT_EQ(r.detail, "cycle");
  EXPECT_EQ(r.trace.size(), 2u);
}

TEST_F(PlannerTest, NoPrecWhenThePreconditionIsEmpty) {
  o_->set_rule("Open(door_red)", nullptr, 0.3f);  // not reachable, all-Null precondition
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kNoPrec);
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_TRUE(r.trace[1].goal.empty());
  EXPECT_EQ(r.detail, "empty precondition at depth 1");
}

TEST_F(PlannerTest, MaxIterAfterTenRounds) {
  // A block whose precondition is itself and never reachable: 10 rounds, then Max Iter.
  o_->set_rule("Open(door_red)", "Open(door_red)", 0.5f);  // exactly 0.5 is not reachable
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kMaxIter);
  EXPECT_EQ(r.trace.size(), 10u);
  EXPECT_EQ(o_->regress_calls, 10);
  EXPECT_EQ(r.detail, "depth 10 reached");
}

TEST_F(PlannerTest, DepthIsConfigurable) {
  RegressionPlanner::Config c;
  c.options.max_depth = 3;
  make_planner(c);
  o_->set_rule("Open(door_red)", "Open(door_red)", 0.0f);
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kMaxIter);
  EXPECT_EQ(r.trace.size(), 3u);
}

// A precondition over the atom limit ends the plan as No Prec without serializing it (E-16).
TEST_F(PlannerTest, NoPrecWhenThePreconditionIsTooLarge) {
  const char* large = "Open(door_green) & Open(door_blue) & !Locked(door_red)";
  RegressionPlanner::Config c;
  c.options.max_precondition_atoms = 2;
  make_planner(c);
  o_->set_rule("Open(door_red)", large, 0.0f);
  auto r = planner_->plan_observed(g("Open(door_red)"));
  EXPECT_EQ(r.status, PlanStatus::kNoPrec);
  EXPECT_EQ(r.detail, "precondition of 3 atoms at depth 0 (limit 2)");
  EXPECT_EQ(r.trace.size(), 1u);
  EXPECT_EQ(o_->regress_calls, 1);
  // At the limit it regresses as before.
  c.options.max_precondition_atoms = 3;
  make_planner(c);
  o_->set_rule("Open(door_red)", large, 0.0f);
  EXPECT_GT(planner_->plan_observed(g("Open(door_red)")).trace.size(), 1u);
  c.options.max_precondition_atoms = 0;
  EXPECT_FALSE(RegressionPlanner::create(std::make_unique<ScriptedOracle>(d_), c).ok());
}

TEST_F(PlannerTest, FocusHeadReplacesSerialization) {
  auto o = std::make_unique<ScriptedOracle>(d_);
  o->focus_rules[g("Open(door_red) & Open(door_blue)")] = g("Open(door_blue)");
  o->set_rule("Open(door_blue)", nullptr, 0.9f);
  auto* raw = o.get();
  RegressionPlanner::Config c;
  c.name = "rp-only";
  c.use_focus_head = true;
  auto p = RegressionPlanner::create(std::move(o), c);
  ASSERT_TRUE(p.ok());
  auto r = (*p)->plan_observed(g("Open(door_red) & Open(door_blue)"));
  ASSERT_EQ(r.status, PlanStatus::kSubgoal);
  EXPECT_EQ(text(r.subgoal), "Open(door_blue)");
  EXPECT_EQ(raw->satisfied_calls, 0);
}

TEST_F(PlannerTest, CreateRejectsBadConfigs) {
  RegressionPlanner::Config c;
  c.use_focus_head = true;
  auto p = RegressionPlanner::create(std::make_unique<ScriptedOracle>(d_), c);
  EXPECT_FALSE(p.ok());
  RegressionPlanner::Config bad;
  bad.options.max_depth = 0;
  EXPECT_FALSE(RegressionPlanner::create(std::make_unique<ScriptedOracle>(d_), bad).ok());
  bad.options.max_depth = 10;
  bad.options.reachable_threshold = 1.5f;
  EXPECT_FALSE(RegressionPlanner::create(std::make_unique<ScriptedOracle>(d_), bad).ok());
}

}  // namespace
}  // namespace rpn::planning
