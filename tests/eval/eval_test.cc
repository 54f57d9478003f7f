// The evaluation loop on the real grid env: every error category from a constructed case, the
// ground-truth ("oracle") planner's success on every grid task, and determinism across runs and
// worker counts.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "rpn/base/rng.h"
#include "rpn/envs/expert.h"
#include "rpn/envs/grid/grid_tasks.h"
#include "rpn/eval/episode_record.h"
#include "rpn/eval/evaluate.h"
#include "rpn/planning/ground_truth_oracle.h"
#include "rpn/symbolic/goal_text.h"
#include "support/domains.h"

namespace rpn::eval {
namespace {

// A planner that answers every call the same way, computed from the problem by a rule given by
// the test: a constructed case per error category.
class RulePlanner final : public planning::Planner {
 public:
  using Rule = std::function<planning::PlanResult(const envs::Env&)>;
  explicit RulePlanner(Rule rule) : rule_(std::move(rule)) {}
  std::string_view name() const override { return "rule"; }
  planning::PlanResult plan(const envs::Env& env, const symbolic::Goal&) override {
    return rule_(env);
  }

 private:
  Rule rule_;
};

std::unique_ptr<envs::Env> make_env(const char* task) {
  auto e = envs::grid::make_grid_env(task);
  EXPECT_TRUE(e.ok()) << task;
  return std::unique_ptr<envs::Env>(std::move(*e));
}

planning::PlanResult subgoal(const envs::Env& env, const std::string& text) {
  planning::PlanResult r;
  r.status = planning::PlanStatus::kSubgoal;
  auto g = symbolic::parse_goal(*env.domain(), text);
  EXPECT_TRUE(g.ok()) << text;
  r.subgoal = *g;
  return r;
}

// The colour of a RoomGoal task's target (its goal atom's object name suffix).
std::string target_colour(const envs::Env& env) {
  const auto name = env.domain()->entity_name(env.problem().goal.at(0).entity);
  return name.substr(name.find('_') + 1);
}

EpisodeResult run(const char* task, uint64_t seed, RulePlanner::Rule rule, int limit = 100) {
  auto env = make_env(task);
  auto inst = envs::draw_solvable(*env, seed, 100);
  EXPECT_TRUE(inst.ok());
  RulePlanner planner(std::move(rule));
  EpisodeOptions o;
  o.max_planner_calls = limit;
  return run_episode(*env, planner, o);
}

TEST(EpisodeTest, NetworkErrorsEndTheEpisode) {
  for (auto status : {planning::PlanStatus::kAllSat, planning::PlanStatus::kNoPrec,
                      planning::PlanStatus::kMaxIter}) {
    auto r = run("doorkey-d2", 1, [&](const envs::Env&) {
      planning::PlanResult p;
      p.status = status;
      p.detail = "constructed";
      return p;
    });
    EXPECT_EQ(outcome_name(r.outcome), planning::plan_status_name(status));
    EXPECT_EQ(r.planner_calls, 1);
    EXPECT_EQ(r.primitive_actions, 0);
    EXPECT_EQ(r.detail, "constructed");
    EXPECT_EQ(r.subgoal_completion, 0.0);
  }
}

TEST(EpisodeTest, TwoUnrelatedAtomsAreBadGoal) {
  auto r = run("roomgoal-kdg", 3, [](const envs::Env& env) {
    const auto c = target_colour(env);
    return subgoal(env, "Holding(key_" + c + ") & On(floor_" + c + ")");
  });
  EXPECT_EQ(r.outcome, Outcome::kBadGoal);
  EXPECT_EQ(r.planner_calls, 1);
}

TEST(EpisodeTest, PredictedMissingAtomIsBadGoal) {
  // G-7: a predicted Missing atom never crashes; the controller rejects it.
  auto r =
      run("doorkey-d2", 4, [](const envs::Env& env) { return subgoal(env, "Missing(key_red)"); });
  EXPECT_EQ(r.outcome, Outcome::kBadGoal);
}

TEST(EpisodeTest, TileBehindAClosedDoorIsControllerFailure) {
  // RoomGoal doors all start closed and controllers never open doors: the target tile is
  // unreachable.
  auto r = run("roomgoal-kdg", 5, [](const envs::Env& env) {
    return subgoal(env, "On(floor_" + target_colour(env) + ")");
  });
  EXPECT_EQ(r.outcome, Outcome::kController);
  EXPECT_FALSE(r.detail.empty());
}

TEST(EpisodeTest, ToggleOfALockedDoorWithoutKeyRunsOutOfSteps) {
  // k-d's target door is always locked: Open(door) without the key is a silent no-op (G-17),
  // so the episode runs out of planner calls.
  auto r = run(
      "roomgoal-kd", 6,
      [](const envs::Env& env) { return subgoal(env, "Open(door_" + target_colour(env) + ")"); },
      7);
  EXPECT_EQ(r.outcome, Outcome::kMaxStep);
  EXPECT_EQ(r.planner_calls, 7);
  EXPECT_EQ(r.latency_ms.size(), 7u);
  EXPECT_EQ(r.subgoal_completion, 0.0);
}

TEST(EpisodeTest, OraclePlannerSucceedsWithTheExpertsMacros) {
  auto env = make_env("doorkey-d4");
  auto inst = envs::draw_solvable(*env, 11, 100);
  ASSERT_TRUE(inst.ok());
  auto planner = planning::make_oracle_planner(env->domain());
  ASSERT_TRUE(planner.ok());
  std::vector<Decision> decisions;
  EpisodeOptions o;
  o.on_decision = [&](const Decision& d) { decisions.push_back(d); };
  auto r = run_episode(*env, **planner, o);
  EXPECT_EQ(r.outcome, Outcome::kSuccess);
  EXPECT_EQ(r.subgoal_completion, 1.0);
  EXPECT_EQ(r.macros, inst->expert_macros);
  ASSERT_EQ(static_cast<int>(decisions.size()), r.planner_calls);
  int actions = 0;
  for (const auto& d : decisions) {
    EXPECT_TRUE(d.executed);
    EXPECT_EQ(d.macro.status, envs::MacroStatus::kOk);
    actions += d.macro.primitive_actions;
  }
  EXPECT_EQ(actions, r.primitive_actions);
  EXPECT_GT(actions, 0);
  ASSERT_FALSE(decisions.empty());
  EXPECT_TRUE(decisions.back().goal_holds);
}

EvalReport oracle_eval(const char* task, int trials, int seeds, int workers) {
  EvalOptions o;
  o.trials = trials;
  o.seeds = seeds;
  o.workers = workers;
  auto r = evaluate(
      o, [task]() -> Result<std::unique_ptr<envs::Env>> { return make_env(task); },
      [task]() { return planning::make_oracle_planner(make_env(task)->domain()); });
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return *r;
}

TEST(EvaluateTest, OracleSolvesEveryGridTask) {
  // The upper-bound row: >= 99 % of expert-solvable instances, 200 trials per task.
  for (const char* task : {"doorkey-d1", "doorkey-d2", "doorkey-d3", "doorkey-d4", "doorkey-d5",
                           "doorkey-d6", "roomgoal-kd", "roomgoal-dg", "roomgoal-kdg"}) {
    const auto r = oracle_eval(task, 200, 1, 2);
    EXPECT_GE(r.success_rate.mean, 0.99) << task << "\n" << format_report(r);
    EXPECT_EQ(r.decisions, static_cast<int64_t>(r.planner_calls.mean * 200 + 0.5)) << task;
  }
}

TEST(EvaluateTest, DeterministicAcrossRunsAndWorkers) {
  const auto a = oracle_eval("roomgoal-kdg", 60, 2, 1);
  const auto b = oracle_eval("roomgoal-kdg", 60, 2, 2);
  const auto c = oracle_eval("roomgoal-kdg", 60, 2, 2);
  EXPECT_EQ(a.outcomes_hash, b.outcomes_hash);
  EXPECT_EQ(b.outcomes_hash, c.outcomes_hash);
  EXPECT_EQ(a.success_rate.mean, b.success_rate.mean);
  EXPECT_EQ(a.primitive_actions.mean, b.primitive_actions.mean);
  EXPECT_EQ(a.expert_rejections, b.expert_rejections);
  // RoomGoal rejects a good fraction of layouts (about 20 %, docs/decisions.md G-12).
  EXPECT_GT(a.expert_rejections, 0);
  // Another first seed gives other instances.
  EvalOptions o;
  o.trials = 60;
  o.seeds = 2;
  o.first_seed = 100;
  auto d = evaluate(
      o, []() -> Result<std::unique_ptr<envs::Env>> { return make_env("roomgoal-kdg"); },
      []() { return planning::make_oracle_planner(make_env("roomgoal-kdg")->domain()); });
  ASSERT_TRUE(d.ok());
  EXPECT_NE(d->outcomes_hash, a.outcomes_hash);
}

TEST(EvaluateTest, StandardErrorOverSeeds) {
  const auto r = oracle_eval("doorkey-d2", 20, 3, 1);
  ASSERT_EQ(r.per_seed.size(), 3u);
  double m = 0;
  for (const auto& s : r.per_seed) m += s.success_rate;
  EXPECT_DOUBLE_EQ(r.success_rate.mean, m / 3);
  int sum = 0;
  for (int o = 0; o < kNumOutcomes; ++o) sum += r.per_seed[0].outcomes[static_cast<size_t>(o)];
  EXPECT_EQ(sum, 20);  // every episode in exactly one category
  const auto j = report_to_json(r, {{"git_revision", "x"}}, nullptr);
  EXPECT_EQ(j["task"], "doorkey-d2");
  EXPECT_EQ(j["config"]["seeds"].size(), 3u);
  EXPECT_TRUE(j["errors"].contains("max_step"));
}

TEST(EvaluateTest, FailuresAreListedForReplay) {
  // One planner call is too few for DoorKey D=4, so nearly every episode fails (Max Step): the
  // report lists the first 100 unsuccessful ones in (seed, trial) order, and each replays to the
  // same outcome as `rpn plan --seed S --trial T` runs it.
  EvalOptions o;
  o.trials = 70;
  o.seeds = 2;
  o.max_planner_calls = 1;
  const char* task = "doorkey-d4";
  auto r = evaluate(
      o, [task]() -> Result<std::unique_ptr<envs::Env>> { return make_env(task); },
      [task]() { return planning::make_oracle_planner(make_env(task)->domain()); });
  ASSERT_TRUE(r.ok()) << r.error().message;
  int64_t failed = 0;
  for (const auto& st : r->per_seed) {
    failed += st.trials - st.outcomes[static_cast<size_t>(Outcome::kSuccess)];
  }
  ASSERT_GT(failed, 100);
  ASSERT_EQ(r->failures.size(), EvalReport::kMaxListedFailures);
  for (size_t i = 1; i < r->failures.size(); ++i) {
    const auto& a = r->failures[i - 1];
    const auto& b = r->failures[i];
    EXPECT_TRUE(a.seed < b.seed || (a.seed == b.seed && a.trial < b.trial)) << i;
  }
  EXPECT_EQ(r->failures.back().seed, 1u);  // the list goes on into the second seed
  for (size_t i = 0; i < 3; ++i) {
    const FailedTrial& f = r->failures[i];
    EXPECT_NE(f.outcome, Outcome::kSuccess);
    auto env = make_env(task);
    ASSERT_TRUE(envs::draw_solvable(*env,
                                    derive_seed(f.seed, "eval", static_cast<uint64_t>(f.trial)),
                                    o.max_expert_tries)
                    .ok());
    auto planner = planning::make_oracle_planner(env->domain());
    ASSERT_TRUE(planner.ok());
    EpisodeOptions eo;
    eo.max_planner_calls = 1;
    const EpisodeResult e = run_episode(*env, **planner, eo);
    EXPECT_EQ(e.outcome, f.outcome) << i;
    EXPECT_EQ(e.detail, f.detail) << i;
  }
  const auto j = report_to_json(*r, {{"git_revision", "x"}}, nullptr);
  ASSERT_EQ(j["failures"].size(), EvalReport::kMaxListedFailures);
  EXPECT_EQ(j["failures"][0]["seed"], r->failures[0].seed);
  EXPECT_EQ(j["failures"][0]["trial"], r->failures[0].trial);
  EXPECT_EQ(j["failures"][0]["outcome"], std::string(outcome_key(r->failures[0].outcome)));
  const std::string text = format_report(*r);
  EXPECT_NE(text.find(fmt::format("({} in all; --out lists the first 100)", failed)),
            std::string::npos)
      << text;
  // A run without failures lists none.
  EXPECT_TRUE(oracle_eval("doorkey-d2", 20, 1, 1).failures.empty());
}

TEST(EvaluateTest, BadOptionsAreErrors) {
  EvalOptions o;
  o.trials = 0;
  EXPECT_FALSE(o.validate().ok());
  o.trials = 1;
  o.workers = 0;
  EXPECT_FALSE(o.validate().ok());
}

// The kitchen viewer's per-crop notes: each depth-0 goal atom under its entity's first object
// with the satisfied head's p, and the subgoal's objects framed with p(reachable).
TEST(CropNotes, SatisfiedUnderEachObjectAndTheSubgoalFramed) {
  const auto d = rpn::testing::kitchenette_domain();
  auto goal = symbolic::parse_goal(*d, "Cooked(tomato) & On(tomato, pot) & !Activated(stove)");
  ASSERT_TRUE(goal.ok());
  planning::PlanResult r;
  r.status = planning::PlanStatus::kSubgoal;
  planning::PlanRound first;
  first.serialization.atoms = goal->atoms();  // canonical: Cooked(tomato), !Activated(stove),
  first.serialization.p_satisfied = {0.25f, 0.5f, 0.1f};  // On(tomato, pot)
  planning::PlanRound last;
  last.p_reachable = 0.75f;
  r.trace = {first, last};
  r.subgoal = *symbolic::parse_goal(*d, "On(pot, stove)");
  const auto notes = plan_crop_notes(*d, r);
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0].lines, (std::vector<std::string>{"Cooked 0.25", "On pot 0.10"}));
  EXPECT_FALSE(notes[0].highlight);
  EXPECT_EQ(notes[1].lines, (std::vector<std::string>{"subgoal p=0.75"}));
  EXPECT_TRUE(notes[1].highlight);
  EXPECT_EQ(notes[2].lines, (std::vector<std::string>{"!Activated 0.50", "subgoal p=0.75"}));
  EXPECT_TRUE(notes[2].highlight);
  // A plan that ends without a subgoal frames nothing.
  r.status = planning::PlanStatus::kMaxIter;
  for (const auto& n : plan_crop_notes(*d, r)) EXPECT_FALSE(n.highlight);
}

}  // namespace
}  // namespace rpn::eval
