// KitchenEnv: the initial scene, the symbolic rules, the macros and the expert (docs/decisions.md
// K-18..K-22, D-17).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rpn/envs/expert.h"
#include "rpn/envs/kitchen/kitchen_env.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs::kitchen {
namespace {

std::unique_ptr<KitchenEnv> make_env(int i = 3, int d = 2, bool teleport = true) {
  KitchenEnvOptions o;
  o.task = KitchenTaskSpec{.ingredients = i, .dishes = d, .max_per_dish = i};
  o.controller.teleport = teleport;
  auto env = KitchenEnv::create(o);
  EXPECT_TRUE(env.ok()) << (env.ok() ? "" : env.error().message);
  return std::move(*env);
}

symbolic::Goal goal(const std::string& text) {
  auto g = symbolic::parse_goal(*kitchen_domain(), text);
  EXPECT_TRUE(g.ok()) << text;
  return *g;
}

TEST(KitchenEnv, InitialOnFacts) {
  auto env = make_env();
  for (uint64_t seed : {0ull, 1ull, 2ull, 3ull, 4ull}) {
    env->reset(seed);
    for (const ObjectId o : {kCabbage, kTomato, kPumpkin, kPear, kOrange, kBanana, kPlate0, kPlate1,
                             kPlate2, kStove, kSink, kServing1, kServing2, kServing3, kTray}) {
      EXPECT_TRUE(env->on(o, kTable)) << object_info(o).name << " seed " << seed;
    }
    EXPECT_TRUE(env->on(kPot, kTray)) << seed;
    EXPECT_TRUE(env->on(kPan, kTray)) << seed;
    EXPECT_FALSE(env->on(kPot, kTable)) << seed;
    EXPECT_EQ(env->integrity_violation(), "") << seed;
    // Nothing grasped, cooked, cleaned or active.
    for (int i = 0; i < kNumObjects; ++i) {
      for (int p = 0; p < 4; ++p) EXPECT_FALSE(env->flag(ObjectId{i}, p));
    }
  }
}

TEST(KitchenEnv, SameSeedSameScene) {
  auto a = make_env();
  auto b = make_env();
  a->reset(42);
  b->reset(7);
  b->reset(42);
  EXPECT_EQ(a->meal_index(), b->meal_index());
  EXPECT_EQ(a->plates(), b->plates());
  for (int i = 0; i < kNumObjects; ++i) {
    EXPECT_EQ(a->world().pose(ObjectId{i}), b->world().pose(ObjectId{i}));
  }
  EXPECT_EQ(a->symbolic_state(), b->symbolic_state());
  a->reset(43);
  bool differs = false;
  for (int i = 0; i < kNumObjects; ++i) {
    differs = differs || !(a->world().pose(ObjectId{i}) == b->world().pose(ObjectId{i}));
  }
  EXPECT_TRUE(differs);
}

TEST(KitchenEnv, ControllerRejectsBadGoals) {
  auto env = make_env();
  env->reset(0);
  EXPECT_EQ(env->execute(goal("Cooked(cabbage)")).status, MacroStatus::kBadGoal);
  EXPECT_EQ(env->execute(goal("On(cabbage, sink) & On(tomato, sink)")).status,
            MacroStatus::kBadGoal);
  EXPECT_EQ(env->execute(goal("On(cabbage, sink) & Cleaned(cabbage) & Cooked(cabbage)")).status,
            MacroStatus::kBadGoal);
  EXPECT_EQ(env->execute(goal("!On(cabbage, sink)")).status, MacroStatus::kBadGoal);
  // Not applicable: the sink is not graspable, the table cannot be activated.
  const auto sink = env->execute(goal("On(sink, pot)"));
  EXPECT_EQ(sink.status, MacroStatus::kControllerFailure);
  EXPECT_NE(sink.detail.find("not graspable"), std::string::npos);
  EXPECT_EQ(env->execute(goal("Activated(table)")).status, MacroStatus::kControllerFailure);
  EXPECT_EQ(sink.primitive_actions, 0);
}

TEST(KitchenEnv, PickPlaceAndStateRules) {
  auto env = make_env();
  env->reset(5);
  std::vector<int> actions;
  auto hook = [&](int a) { actions.push_back(a); };
  // An uncleaned veggie in the pot on an active stove stays raw (K-19).
  ASSERT_EQ(env->execute(goal("On(pot, stove)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->on(kPot, kStove));
  EXPECT_FALSE(env->on(kPot, kTray));
  ASSERT_EQ(env->execute(goal("On(cabbage, pot)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->on(kCabbage, kPot));
  ASSERT_EQ(env->execute(goal("Activated(stove)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->flag(kStove, kActivated));
  EXPECT_FALSE(env->flag(kCabbage, kCooked));
  // Activating twice is not applicable.
  EXPECT_EQ(env->execute(goal("Activated(stove)")).status, MacroStatus::kControllerFailure);
  // Cleaned on an active sink, then cooked once back in the pot.
  ASSERT_EQ(env->execute(goal("On(cabbage, sink)"), hook).status, MacroStatus::kOk);
  EXPECT_FALSE(env->flag(kCabbage, kCleaned));
  ASSERT_EQ(env->execute(goal("Activated(sink)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->flag(kCabbage, kCleaned));
  ASSERT_EQ(env->execute(goal("On(cabbage, pot)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->flag(kCabbage, kCooked));
  // A fruit is not cooked in the pot.
  ASSERT_EQ(env->execute(goal("On(pear, sink)"), hook).status, MacroStatus::kOk);
  EXPECT_TRUE(env->flag(kPear, kCleaned));
  ASSERT_EQ(env->execute(goal("On(pear, pot)"), hook).status, MacroStatus::kOk);
  EXPECT_FALSE(env->flag(kPear, kCooked));
  // pick, place per On; activate alone.
  EXPECT_EQ(actions, (std::vector<int>{1, 2, 1, 2, 3, 1, 2, 3, 1, 2, 1, 2, 1, 2}));
  // Cannot pick the pot while the cabbage and pear are in it.
  const auto blocked = env->execute(goal("On(pot, serving1)"));
  EXPECT_EQ(blocked.status, MacroStatus::kControllerFailure);
  EXPECT_EQ(env->integrity_violation(), "");
}

// The scene of kitchen-i6-d1 trial 60 (docs/decisions.md K-16), the bodies that do not matter
// moved off the table: the orange lies close beside the pan on the stove, and the palm fits only
// at a yaw between the reference's four grasps.
TEST(KitchenEnv, PickTurnsTheWristBesideThePan) {
  for (const bool teleport : {true, false}) {
    auto env = make_env(6, 1, teleport);
    env->reset(0);
    for (const ObjectId o :
         {kCabbage, kTomato, kPumpkin, kPear, kBanana, kPlate0, kPlate1, kPlate2, kPot}) {
      env->set_pose(o, Pose{{-3.0 + 0.4 * o.index, 5.0, -2.0}, 0});
    }
    env->set_pose(kPan, Pose{{0.407, -0.168, 0.068}, 0.70});
    env->set_pose(kOrange, Pose{{0.299, -0.154, 0.003}, -0.56});
    ASSERT_TRUE(env->on(kPan, kStove));
    ASSERT_TRUE(env->on(kOrange, kTable));
    const MacroOutcome out = env->execute(goal("On(orange, sink)"));
    ASSERT_EQ(out.status, MacroStatus::kOk) << out.detail;
    EXPECT_TRUE(env->on(kOrange, kSink));
    // The hand keeps the grasp's yaw relative to the orange: not a multiple of pi/2.
    const double rel = env->world().gripper().yaw - env->world().pose(kOrange).yaw;
    const double quarter = std::numbers::pi / 2;
    const double off = std::remainder(rel, quarter);
    EXPECT_GT(std::abs(off), 0.1) << "relative yaw " << rel;
  }
}

// Teleport (dataset generation) tries the higher lifts of motion planning when the 0.1 m hover
// breaks the support relation (docs/decisions.md K-17): before, the pan lifted 0.1 m off the
// tray often read as resting on the pot (its AABB top is the handle end), and the expert failed.
TEST(KitchenEnv, TeleportPickLiftsHigherWhenTheHoverWouldRest) {
  auto env = make_env(3, 2, /*teleport=*/true);
  int failed = 0, hover = 0;
  for (uint64_t seed = 0; seed < 60; ++seed) {
    env->reset(seed);
    const ExpertResult r = run_expert(*env);
    if (r.ok()) continue;
    ++failed;
    if (r.reason.find("the hover would support a body") != std::string::npos) ++hover;
  }
  EXPECT_EQ(hover, 0) << failed << " expert failures";
  EXPECT_LE(failed, 10);  // measured: 6 of 60 (15, 9 of them at the hover, with 0.1 m only)
}

TEST(KitchenEnv, SymbolicStateLayout) {
  auto env = make_env();
  env->reset(1);
  const auto s = env->symbolic_state();
  const auto& d = *kitchen_domain();
  ASSERT_EQ(s.size(), 342u * 5u);
  EXPECT_EQ(s[static_cast<size_t>(d.cell(d.pair_entity(kPot.index, kTray.index), kOn))], 1);
  EXPECT_EQ(s[static_cast<size_t>(d.cell(d.pair_entity(kTray.index, kPot.index), kOn))], 0);
  // Unary entities never carry On, pairs never carry unary predicates, self pairs are never On.
  for (int e = 0; e < d.num_entities(); ++e) {
    for (int p = 0; p < 5; ++p) {
      if (d.is_pair(e) != (p == kOn)) {
        EXPECT_EQ(s[static_cast<size_t>(d.cell(e, p))], 0);
      }
    }
  }
  for (int i = 0; i < kNumObjects; ++i) {
    EXPECT_EQ(s[static_cast<size_t>(d.cell(d.pair_entity(i, i), kOn))], 0);
  }
}

// The worked example of K-22: 26 primitive actions (27 records), every goal atom
// holding at the end, integrity at every step.
TEST(KitchenEnv, ExpertSolvesTheWorkedExample) {
  auto env = make_env();
  int solved = 0;
  for (uint64_t seed = 0; seed < 6 && solved < 2; ++seed) {
    env->reset_meal(3, {2, 0, 1}, seed);
    int steps = 0;
    std::string violation;
    const auto r = run_expert(*env, [&](int, int) {
      ++steps;
      if (violation.empty()) violation = env->integrity_violation();
    });
    if (!r.ok()) continue;  // a rare controller failure is redrawn (D-4)
    ++solved;
    EXPECT_EQ(r.primitive_actions, 26);
    EXPECT_EQ(steps, 26);
    EXPECT_EQ(violation, "");
    EXPECT_EQ(env->integrity_violation(), "");
    for (const auto& a : env->problem().goal) {
      EXPECT_EQ(
          env->symbolic_state()[static_cast<size_t>(kitchen_domain()->cell(a.entity, a.predicate))],
          1)
          << symbolic::format_atom(*kitchen_domain(), a);
    }
  }
  EXPECT_EQ(solved, 2);
}

// Records per episode (actions + 1) for kitchen-i3-d2 are 25, 27 or 29 (K-22).
TEST(KitchenEnv, RecordsPerEpisodeForTheTrainingTask) {
  auto env = make_env();
  int rejected = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    auto inst = draw_solvable(*env, seed, 10);
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    rejected += inst->rejected;
    const int records = inst->expert_actions + 1;
    EXPECT_TRUE(records == 25 || records == 27 || records == 29) << records;
  }
  EXPECT_LE(rejected, 6);
}

TEST(KitchenEnv, EveryTaskSizeSolves) {
  for (const auto& [i, d] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {4, 3}, {6, 3}}) {
    auto env = make_env(i, d);
    auto inst = draw_solvable(*env, 100 + static_cast<uint64_t>(i), 10);
    ASSERT_TRUE(inst.ok()) << inst.error().message;
    EXPECT_LE(inst->expert_macros, 10 * i);  // E-7 leaves room
  }
}

TEST(KitchenEnv, ExpertWithMotionPlanning) {
  auto env = make_env(2, 1, /*teleport=*/false);
  auto inst = draw_solvable(*env, 11, 10);
  ASSERT_TRUE(inst.ok()) << inst.error().message;
  EXPECT_GE(inst->expert_actions, 18);
}

}  // namespace
}  // namespace rpn::envs::kitchen
