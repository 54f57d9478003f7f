#pragma once
// One evaluation episode (docs/decisions.md E-7): up to the task's limit of
// planner calls (100 for the grid); each call plans from the current state, and a subgoal is
// executed by the env's controller to completion (no replanning inside a macro). The episode
// ends in success (the final goal holds after a macro) or in exactly one error category (E-18).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/envs/env.h"
#include "rpn/planning/planner.h"
#include "rpn/symbolic/goal.h"

namespace rpn::eval {

// The paper's outcome of an episode: success or one of its six error categories (E-18).
enum class Outcome : uint8_t {
  kSuccess,
  kAllSat,      // network: serialization found no block (incl. a cyclic block graph)
  kNoPrec,      // network: empty precondition prediction
  kMaxIter,     // network: M regression rounds without a reachable block
  kController,  // environment: the controller found no path / placement
  kBadGoal,     // environment: the controller does not accept the subgoal's form
  kMaxStep,     // environment: the planner-call limit ran out
};
inline constexpr int kNumOutcomes = 7;
inline constexpr std::array<Outcome, kNumOutcomes> kAllOutcomes = {
    Outcome::kSuccess,    Outcome::kAllSat,  Outcome::kNoPrec, Outcome::kMaxIter,
    Outcome::kController, Outcome::kBadGoal, Outcome::kMaxStep};
// "Success", "All Sat", "No Prec", "Max Iter", "Controller", "Bad Goal", "Max Step".
std::string_view outcome_name(Outcome o);
// JSON keys: "success", "all_sat", "no_prec", "max_iter", "controller", "bad_goal", "max_step".
std::string_view outcome_key(Outcome o);
// How a macro ended, as `rpn plan` prints it: "ok", "Bad Goal", "Controller failure".
std::string_view macro_status_name(envs::MacroStatus s);

// One planner call and what the controller did with it.
struct Decision {
  int call = 0;  // 0-based planner call index
  planning::PlanResult plan;
  double latency_ms = 0.0;   // wall time of the planner call
  bool executed = false;     // a macro ran (plan.status == kSubgoal)
  envs::MacroOutcome macro;  // valid when executed
  bool goal_holds = false;   // the final goal holds after this decision
};

struct EpisodeOptions {
  int max_planner_calls = 100;  // E-7 (the task's TaskInfo::max_planner_calls); >= 1
  // Optional: sees every decision (rpn plan prints them), and the env before every primitive
  // action (rpn plan --frames renders them).
  std::function<void(const Decision&)> on_decision;
  envs::BeforeActionHook before_action;
};

struct EpisodeResult {
  Outcome outcome = Outcome::kMaxStep;
  std::string detail;  // e.g. "cycle", the controller's reason; empty on success
  int planner_calls = 0;
  int macros = 0;  // macros executed
  int primitive_actions = 0;
  double subgoal_completion = 0;   // fraction of final-goal atoms holding at the end, in [0, 1]
  std::vector<double> latency_ms;  // (planner_calls) per decision
};

// Runs the planner from the env's current state (the caller reset it) towards the problem's goal.
EpisodeResult run_episode(envs::Env& env, planning::Planner& planner,
                          const EpisodeOptions& options);

}  // namespace rpn::eval
