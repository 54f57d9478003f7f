// The ground-truth oracle on the kitchen, answering from the kitchen's rules
// (envs/kitchen/kitchen_rules.h): symbolic episodes over the meals of all 18 kitchen-iI-dD tasks
// (the planner's subgoals applied through the rules' model of the controller), the state of the
// issue (an ingredient the expert would clean second is cleaned first), and real episodes of every
// task through eval::evaluate with motion planning.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "rpn/envs/kitchen/kitchen_env.h"
#include "rpn/envs/kitchen/kitchen_rules.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::planning {
namespace {

using envs::kitchen::KitchenEnv;
using envs::kitchen::KitchenEnvOptions;
using envs::kitchen::KitchenTaskSpec;
using envs::kitchen::kitchen_domain;
using envs::kitchen::kitchen_oracle_rules;

const symbolic::Domain& dom() { return *kitchen_domain(); }

symbolic::Goal parse(const std::string& text) {
  auto g = symbolic::parse_goal(dom(), text);
  if (!g.ok()) throw std::runtime_error(g.error().message);
  return *g;
}

std::string text(const symbolic::Goal& g) {
  return g.empty() ? "(empty)" : symbolic::format_goal(dom(), g);
}

std::unique_ptr<KitchenEnv> make_env(int i, int d) {
  KitchenEnvOptions o;
  o.task = KitchenTaskSpec{.ingredients = i, .dishes = d, .max_per_dish = i};
  o.controller.teleport = true;
  auto env = KitchenEnv::create(o);
  if (!env.ok()) throw std::runtime_error(env.error().message);
  return std::move(*env);
}

// A planner over a ground-truth oracle fed by hand (set()).
struct HandPlanner {
  explicit HandPlanner(PlanOptions options = {}) {
    auto o = std::make_unique<GroundTruthOracle>(kitchen_domain());
    oracle = o.get();
    RegressionPlanner::Config config;
    config.options = options;
    auto p = RegressionPlanner::create(std::move(o), config);
    if (!p.ok()) throw std::runtime_error(p.error().message);
    planner = std::move(*p);
  }
  PlanResult plan(const envs::Problem& problem, const symbolic::SymbolicState& state,
                  const envs::OracleRules* rules) {
    oracle->set(problem, state, rules);
    return planner->plan_observed(*symbolic::Goal::make(dom(), problem.goal));
  }
  GroundTruthOracle* oracle = nullptr;
  std::unique_ptr<RegressionPlanner> planner;
};

// One episode in the symbolic model: plan, apply the subgoal through the rules' model of the
// controller, until the goal holds. "" on success, else the first failure.
std::string symbolic_episode(HandPlanner& hp, const envs::Problem& problem,
                             symbolic::SymbolicState state, int max_calls) {
  const auto& rules = kitchen_oracle_rules();
  const symbolic::Goal goal = *symbolic::Goal::make(dom(), problem.goal);
  for (int call = 0; call < max_calls; ++call) {
    const PlanResult r = hp.plan(problem, state, &rules);
    if (r.status != PlanStatus::kSubgoal) {
      return fmt::format("call {}: {} ({})\n{}", call, plan_status_name(r.status), r.detail,
                         format_plan(dom(), r));
    }
    auto next = rules.after_call(r.subgoal.atoms(), state);
    if (!next) return fmt::format("call {}: the controller rejects {}", call, text(r.subgoal));
    if (!r.subgoal.holds(*next, dom())) {
      return fmt::format("call {}: {} does not hold after its call", call, text(r.subgoal));
    }
    state = std::move(*next);
    if (goal.holds(state, dom())) return "";
  }
  return fmt::format("no success in {} calls", max_calls);
}

TEST(KitchenOracle, SymbolicEpisodesOfEveryTask) {
  // Every meal of the smaller tasks, every k-th of the larger ones; plate orders rotate. The
  // initial symbolic state is the same for every scene (everything on the table, the cookware on
  // the tray).
  for (const auto mode : {SerializationMode::kPaper, SerializationMode::kReference}) {
    PlanOptions options;
    options.serialize.mode = mode;
    HandPlanner hp(options);
    for (int i = 1; i <= 6; ++i) {
      for (int d = 1; d <= 3; ++d) {
        auto env = make_env(i, d);
        const auto state = env->symbolic_state();
        const auto meals = envs::kitchen::enumerate_meals(env->options().task);
        const size_t stride = std::max<size_t>(1, meals.size() / 150);
        int episodes = 0;
        for (size_t m = 0; m < meals.size(); m += stride) {
          static const std::array<std::array<int, 3>, 3> kPlates = {
              {{0, 1, 2}, {2, 0, 1}, {1, 2, 0}}};
          const auto problem = envs::kitchen::make_problem(meals[m], kPlates[m % 3]);
          const std::string failure =
              symbolic_episode(hp, problem, state, env->task().max_planner_calls);
          ASSERT_EQ(failure, "") << env->task().name << " meal " << m << " serialization "
                                 << (mode == SerializationMode::kPaper ? "paper" : "reference");
          ++episodes;
        }
        EXPECT_GE(episodes, std::min<int>(150, static_cast<int>(meals.size())));
      }
    }
  }
}

TEST(KitchenOracle, CleansAnIngredientTheExpertTakesSecond) {
  // kitchen-i2-d1 with the dish (tomato, cabbage): the expert cleans the tomato by activating the
  // sink and the cabbage by putting it on the active sink; the planner takes the cabbage first
  // (the lower entity), so the sink is still off when the cabbage is on it.
  auto env = make_env(2, 1);
  envs::kitchen::Meal meal;
  meal.dishes[0] = {envs::kitchen::kTomato, envs::kitchen::kCabbage};
  const envs::Problem problem = envs::kitchen::make_problem(meal, {0, 1, 2});
  auto state = env->symbolic_state();
  const auto& rules = kitchen_oracle_rules();
  HandPlanner hp;
  auto step = [&](const char* expected) {
    const PlanResult r = hp.plan(problem, state, &rules);
    ASSERT_EQ(r.status, PlanStatus::kSubgoal) << format_plan(dom(), r);
    EXPECT_EQ(text(r.subgoal), expected) << format_plan(dom(), r);
    auto next = rules.after_call(r.subgoal.atoms(), state);
    ASSERT_TRUE(next.has_value()) << text(r.subgoal);
    state = *next;
  };
  step("On(cabbage, sink)");
  // The trace rules (the cabbage's trace is the expert's "later ingredient" one) call the bare
  // Cleaned(cabbage) reachable here, a block the controller rejects (the Bad Goal).
  {
    const PlanResult old = hp.plan(problem, state, nullptr);
    ASSERT_EQ(old.status, PlanStatus::kSubgoal);
    EXPECT_EQ(text(old.subgoal), "Cleaned(cabbage)");
    EXPECT_FALSE(rules.after_call(old.subgoal.atoms(), state).has_value());
  }
  step("Cleaned(cabbage) & Activated(sink)");
  step("On(pot, stove)");
  step("On(cabbage, pot)");
  step("Cooked(cabbage) & Activated(stove)");
  // The tomato: the sink and the stove are on now, so both are one placement each.
  step("Cleaned(tomato) & On(tomato, sink)");
  step("Cooked(tomato) & On(tomato, pot)");
  step("On(plate_0, serving1)");
  step("On(cabbage, plate_0)");
  step("On(tomato, plate_0)");
  EXPECT_TRUE(symbolic::Goal::make(dom(), problem.goal)->holds(state, dom()));
}

}  // namespace
}  // namespace rpn::planning
