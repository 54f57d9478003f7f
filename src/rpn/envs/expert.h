#pragma once
// The scripted expert demonstrator (docs/decisions.md D-17) and the draw of expert-solvable
// instances (D-4) that data generation and evaluation share.
//
// The expert turns the problem's step list into regression traces (symbolic::parse_plan) and runs
// them in order: a trace whose leaf block already holds is skipped, otherwise the env's
// controller executes the leaf. A controller failure, a Bad Goal, a leaf that does not hold after
// its macro, or a final goal that does not hold at the end fails the episode.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/symbolic/regression.h"

namespace rpn::envs {

enum class ExpertStatus : uint8_t {
  kOk,
  kControllerFailure,  // the controller found no path / placement (grid MACRO_FAILURE)
  kBadGoal,            // the controller rejected a leaf block (never for a correct task)
  kLeafNotAchieved,    // a macro ran but its leaf block does not hold afterwards
  kSuboptimal,         // a leaf is unmet although the final goal already holds (D-4)
  kGoalNotReached,     // every trace ran but the final goal does not hold
  kBadPlan,            // parse_plan rejected the problem's steps
};

const char* expert_status_name(ExpertStatus s);

struct ExpertResult {
  ExpertStatus status = ExpertStatus::kOk;
  std::string reason;         // one line when !ok(), e.g. "trace 2: no pose facing key_red"
  int primitive_actions = 0;  // actions executed (also on failure: up to the failing macro)
  int macros = 0;             // leaves executed (skipped traces not counted)
  std::vector<symbolic::ExtendedTrace> traces;  // parse_plan's output, in execution order

  bool ok() const { return status == ExpertStatus::kOk; }
};

// Called with the env in the state *before* each primitive action: the index into
// ExpertResult::traces of the trace being executed, and the action id.
using ExpertHook = std::function<void(int trace_index, int action)>;

// Runs the expert on an env that has just been reset. The hook (optional) sees every action.
ExpertResult run_expert(Env& env, const ExpertHook& hook = {});

// The seed of the attempt-th instance tried for one demonstration or trial with base seed
// `base_seed`: attempt 0 is base_seed itself, attempt t > 0 is derive_seed(base_seed, "retry", t)
// (docs/decisions.md D-4).
uint64_t attempt_seed(uint64_t base_seed, int attempt);

struct SolvableInstance {
  uint64_t seed = 0;  // the accepted instance seed (reset(seed) reproduces the instance)
  int rejected = 0;   // unsolvable instances drawn before it
  int expert_actions = 0;
  int expert_macros = 0;
};

// Draws instances attempt_seed(base_seed, 0), (.., 1), ... until the expert solves one (at most
// max_tries, >= 1) and leaves `env` reset at the accepted seed, so a policy can start from the
// identical initial state. Error (one line) when all max_tries instances are unsolvable.
Result<SolvableInstance> draw_solvable(Env& env, uint64_t base_seed, int max_tries);

}  // namespace rpn::envs
