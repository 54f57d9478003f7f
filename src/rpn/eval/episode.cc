#include "rpn/eval/episode.h"

#include <chrono>

#include "rpn/base/check.h"

namespace rpn::eval {

std::string_view outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kSuccess:
      return "Success";
    case Outcome::kAllSat:
      return "All Sat";
    case Outcome::kNoPrec:
      return "No Prec";
    case Outcome::kMaxIter:
      return "Max Iter";
    case Outcome::kController:
      return "Controller";
    case Outcome::kBadGoal:
      return "Bad Goal";
    case Outcome::kMaxStep:
      return "Max Step";
  }
  return "?";
}

std::string_view outcome_key(Outcome o) {
  switch (o) {
    case Outcome::kSuccess:
      return "success";
    case Outcome::kAllSat:
      return "all_sat";
    case Outcome::kNoPrec:
      return "no_prec";
    case Outcome::kMaxIter:
      return "max_iter";
    case Outcome::kController:
      return "controller";
    case Outcome::kBadGoal:
      return "bad_goal";
    case Outcome::kMaxStep:
      return "max_step";
  }
  return "?";
}

std::string_view macro_status_name(envs::MacroStatus s) {
  switch (s) {
    case envs::MacroStatus::kOk:
      return "ok";
    case envs::MacroStatus::kBadGoal:
      return outcome_name(Outcome::kBadGoal);
    case envs::MacroStatus::kControllerFailure:
      return "Controller failure";
  }
  return "?";
}

namespace {

Outcome outcome_of(planning::PlanStatus s) {
  switch (s) {
    case planning::PlanStatus::kAllSat:
      return Outcome::kAllSat;
    case planning::PlanStatus::kNoPrec:
      return Outcome::kNoPrec;
    case planning::PlanStatus::kMaxIter:
      return Outcome::kMaxIter;
    case planning::PlanStatus::kSubgoal:
      break;
  }
  RPN_CHECK(false, "a subgoal is not an episode outcome");
}

double completion(const envs::Env& env, const symbolic::Goal& goal) {
  if (goal.empty()) return 1.0;
  const auto state = env.symbolic_state();
  int held = 0;
  for (const auto& a : goal.atoms()) {
    const int cell = env.domain()->cell(a.entity, a.predicate);
    held += (state[static_cast<size_t>(cell)] != 0) == a.value ? 1 : 0;
  }
  return static_cast<double>(held) / static_cast<double>(goal.size());
}

}  // namespace

EpisodeResult run_episode(envs::Env& env, planning::Planner& planner,
                          const EpisodeOptions& options) {
  RPN_CHECK(options.max_planner_calls >= 1, "max_planner_calls {} < 1", options.max_planner_calls);
  auto goal_r = symbolic::Goal::make(*env.domain(), env.problem().goal);
  RPN_CHECK(goal_r.ok(), "the task's goal is invalid: {}",
            goal_r.ok() ? "" : goal_r.error().message);
  const symbolic::Goal goal = std::move(*goal_r);
  RPN_CHECK(!goal.empty(), "the task's goal is empty");

  EpisodeResult r;
  r.latency_ms.reserve(static_cast<size_t>(options.max_planner_calls));
  bool done = false;
  for (int call = 0; call < options.max_planner_calls && !done; ++call) {
    Decision d;
    d.call = call;
    // 1. Plan from the current state.
    const auto t0 = std::chrono::steady_clock::now();
    d.plan = planner.plan(env, goal);
    d.latency_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.latency_ms.push_back(d.latency_ms);
    r.planner_calls = call + 1;
    // 2. No subgoal: the planner's error ends the episode.
    if (d.plan.status != planning::PlanStatus::kSubgoal) {
      r.outcome = outcome_of(d.plan.status);
      r.detail = d.plan.detail;
      done = true;
    } else {
      // 3. Run the controller on the subgoal to completion.
      d.executed = true;
      d.macro = env.execute(d.plan.subgoal, options.before_action);
      r.primitive_actions += d.macro.primitive_actions;
      if (d.macro.status == envs::MacroStatus::kBadGoal) {
        r.outcome = Outcome::kBadGoal;
        r.detail = d.macro.detail;
        done = true;
      } else if (d.macro.status == envs::MacroStatus::kControllerFailure) {
        r.outcome = Outcome::kController;
        r.detail = d.macro.detail;
        done = true;
      } else {
        ++r.macros;
        // 4. Success is checked after each macro.
        d.goal_holds = env.holds(goal);
        if (d.goal_holds) {
          r.outcome = Outcome::kSuccess;
          done = true;
        }
      }
    }
    if (options.on_decision) options.on_decision(d);
  }
  if (!done) {
    r.outcome = Outcome::kMaxStep;
    r.detail = "planner-call limit reached";
  }
  r.subgoal_completion = completion(env, goal);
  return r;
}

}  // namespace rpn::eval
