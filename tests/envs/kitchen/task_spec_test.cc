// Kitchen task names, meal enumeration (docs/decisions.md K-22) and the expert problem, with the
// worked trace of K-22.

#include "rpn/envs/kitchen/task_spec.h"

#include <gtest/gtest.h>

#include "rpn/envs/kitchen/task_registration.h"
#include "rpn/symbolic/goal_text.h"
#include "rpn/symbolic/regression.h"

namespace rpn::envs::kitchen {
namespace {

KitchenTaskSpec spec(int i, int d, int m) {
  return KitchenTaskSpec{.ingredients = i, .dishes = d, .max_per_dish = m};
}

TEST(KitchenTasks, CountsMatchTheSpecTable) {
  // K-22: #meals and #splits.
  const struct {
    int i, d, meals, splits;
  } table[] = {{3, 2, 1080, 9},  {2, 1, 90, 3},   {4, 1, 1080, 3},
               {4, 3, 5400, 15}, {6, 1, 2160, 3}, {6, 3, 20160, 28}};
  for (const auto& row : table) {
    const auto s = spec(row.i, row.d, row.i);
    EXPECT_EQ(enumerate_splits(s).size(), static_cast<size_t>(row.splits)) << s.name();
    EXPECT_EQ(enumerate_meals(s).size(), static_cast<size_t>(row.meals)) << s.name();
  }
}

TEST(KitchenTasks, SplitsInFirstSeenOrder) {
  const std::vector<std::array<int, 3>> want = {{0, 3, 0}, {0, 0, 3}, {3, 0, 0},
                                                {1, 2, 0}, {1, 0, 2}, {2, 1, 0},
                                                {2, 0, 1}, {0, 1, 2}, {0, 2, 1}};
  EXPECT_EQ(enumerate_splits(spec(3, 2, 3)), want);
}

TEST(KitchenTasks, EveryIAndDWorks) {
  for (int i = 1; i <= 6; ++i) {
    for (int d = 1; d <= 3; ++d) {
      const auto meals = enumerate_meals(spec(i, d, i));
      ASSERT_FALSE(meals.empty()) << i << " " << d;
      for (const auto& m : meals) {
        size_t n = 0, dishes = 0;
        for (const auto& dish : m.dishes) {
          n += dish.size();
          dishes += dish.empty() ? 0 : 1;
        }
        ASSERT_EQ(n, static_cast<size_t>(i));
        ASSERT_LE(dishes, static_cast<size_t>(d));
      }
    }
  }
}

TEST(KitchenTasks, ParsesNames) {
  auto s = parse_task_name("kitchen-i3-d2");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->ingredients, 3);
  EXPECT_EQ(s->dishes, 2);
  EXPECT_EQ(s->max_per_dish, 3);
  EXPECT_EQ(s->name(), "kitchen-i3-d2");
  auto m = parse_task_name("kitchen-i4-d3-m2");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->max_per_dish, 2);
  EXPECT_EQ(m->name(), "kitchen-i4-d3-m2");
  for (const char* bad : {"kitchen-i7-d1", "kitchen-i3", "kitchen-i3-d2-m1", "kitchen-ix-d1",
                          "kitchen-i3-d4", "grid-i3-d2", "kitchen-i3-d2-m3-x"}) {
    auto r = parse_task_name(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  }
}

TEST(KitchenTasks, RegistryHasEighteenTasksAndTheMVariantsWithStepLimits) {
  TaskRegistry reg;
  register_kitchen_tasks(reg);
  // 18 kitchen-iI-dD and the 21 kitchen-iI-dD-mM with ceil(I / D) <= M < I (K-2).
  ASSERT_EQ(reg.tasks().size(), 18u + 21u);
  int variants = 0;
  for (const auto& t : reg.tasks()) {
    auto s = parse_task_name(t.name);
    ASSERT_TRUE(s.ok()) << t.name;
    EXPECT_EQ(s->name(), t.name);                         // canonical names only
    EXPECT_EQ(t.max_planner_calls, 10 * s->ingredients);  // E-7
    EXPECT_EQ(t.domain, "kitchen");
    if (s->max_per_dish != s->ingredients) {
      ++variants;
      EXPECT_LT(s->max_per_dish, s->ingredients) << t.name;
      EXPECT_GE(s->max_per_dish * s->dishes, s->ingredients) << t.name;
    }
  }
  EXPECT_EQ(variants, 21);
  EXPECT_TRUE(reg.domain("kitchen").ok());
  EXPECT_FALSE(reg.make("kitchen-i9-d1").ok());
  EXPECT_FALSE(reg.make("kitchen-i3-d2-m3").ok());  // M = I: only the short name
  // -mM overrides M: fewer meals than the default task, every meal within the limit.
  ASSERT_NE(reg.find("kitchen-i4-d3-m2"), nullptr);
  auto env = reg.make("kitchen-i4-d3-m2");
  ASSERT_TRUE(env.ok());
  EXPECT_EQ((*env)->task().name, "kitchen-i4-d3-m2");
  const KitchenTaskSpec m2{.ingredients = 4, .dishes = 3, .max_per_dish = 2};
  const KitchenTaskSpec m4{.ingredients = 4, .dishes = 3, .max_per_dish = 4};
  EXPECT_LT(enumerate_meals(m2).size(), enumerate_meals(m4).size());
  for (const Meal& meal : enumerate_meals(m2)) {
    for (const auto& dish : meal.dishes) EXPECT_LE(dish.size(), 2u);
  }
}

TEST(KitchenTasks, GoalInThePapersNotation) {
  const auto& d = *kitchen_domain();
  EXPECT_EQ(d.num_objects(), 18);
  EXPECT_EQ(d.num_entities(), 342);
  EXPECT_EQ(d.num_predicates(), 5);
  auto g =
      symbolic::parse_goal(d, "On(plate_0, serving1) & On(cabbage, plate_0) & Cooked(cabbage)");
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->size(), 3u);
  EXPECT_FALSE(symbolic::parse_goal(d, "On(plate_9, serving1)").ok());
}

// K-22's example: task 3 of 3i_2d_3m_iter, meal ((cabbage), (tomato, pumpkin), ()), plates
// plate/2 -> serving1, plate/0 -> serving2: 20 traces with these leaves.
TEST(KitchenTasks, WorkedTraceOfTheSpec) {
  const auto meals = enumerate_meals(spec(3, 2, 3));
  const Meal& meal = meals[3];
  ASSERT_EQ(meal.dishes[0], std::vector<ObjectId>{kCabbage});
  ASSERT_EQ(meal.dishes[1], (std::vector<ObjectId>{kTomato, kPumpkin}));
  ASSERT_TRUE(meal.dishes[2].empty());
  const Problem p = make_problem(meal, {2, 0, 1});
  const auto& d = *kitchen_domain();
  auto goal = symbolic::Goal::make(d, p.goal);
  ASSERT_TRUE(goal.ok());
  EXPECT_EQ(symbolic::format_goal(d, *goal),
            symbolic::format_goal(
                d, *symbolic::parse_goal(d,
                                         "On(plate_2, serving1) & On(cabbage, plate_2) & "
                                         "Cooked(cabbage) & On(plate_0, serving2) & "
                                         "On(tomato, plate_0) & Cooked(tomato) & "
                                         "On(pumpkin, plate_0) & Cooked(pumpkin)")));
  auto traces = symbolic::parse_plan(p.steps);
  ASSERT_TRUE(traces.ok()) << traces.error().message;
  const std::vector<std::string> leaves = {
      "On(cabbage, sink)",    "Activated(sink) & Cleaned(cabbage)",
      "Cleaned(cabbage)",     "On(pot, stove)",
      "On(cabbage, pot)",     "Activated(stove) & Cooked(cabbage)",
      "Cooked(cabbage)",      "On(plate_2, serving1)",
      "On(cabbage, plate_2)", "Cleaned(tomato) & On(tomato, sink)",
      "Cleaned(tomato)",      "Cooked(tomato) & On(tomato, pot)",
      "Cooked(tomato)",       "On(plate_0, serving2)",
      "On(tomato, plate_0)",  "Cleaned(pumpkin) & On(pumpkin, sink)",
      "Cleaned(pumpkin)",     "Cooked(pumpkin) & On(pumpkin, pot)",
      "Cooked(pumpkin)",      "On(pumpkin, plate_0)",
  };
  ASSERT_EQ(traces->size(), leaves.size());
  for (size_t k = 0; k < leaves.size(); ++k) {
    auto leaf = symbolic::Goal::make(d, (*traces)[k].leaf());
    ASSERT_TRUE(leaf.ok());
    auto want = symbolic::parse_goal(d, leaves[k]);
    ASSERT_TRUE(want.ok()) << leaves[k];
    EXPECT_EQ(symbolic::format_goal(d, *leaf), symbolic::format_goal(d, *want)) << "trace " << k;
  }
  // The first trace has 4 levels (K-22).
  EXPECT_EQ((*traces)[0].num_levels(), 4);
}

}  // namespace
}  // namespace rpn::envs::kitchen
