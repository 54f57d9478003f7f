#include "rpn/envs/expert.h"

#include <fmt/format.h>

#include "rpn/base/rng.h"
#include "rpn/symbolic/goal_text.h"

namespace rpn::envs {

const char* expert_status_name(ExpertStatus s) {
  switch (s) {
    case ExpertStatus::kOk:
      return "ok";
    case ExpertStatus::kControllerFailure:
      return "controller failure";
    case ExpertStatus::kBadGoal:
      return "bad goal";
    case ExpertStatus::kLeafNotAchieved:
      return "leaf not achieved";
    case ExpertStatus::kSuboptimal:
      return "suboptimal";
    case ExpertStatus::kGoalNotReached:
      return "goal not reached";
    case ExpertStatus::kBadPlan:
      return "bad plan";
  }
  return "?";
}

namespace {

ExpertResult fail(ExpertResult r, ExpertStatus s, std::string reason) {
  r.status = s;
  r.reason = std::move(reason);
  return r;
}

}  // namespace

ExpertResult run_expert(Env& env, const ExpertHook& hook) {
  ExpertResult r;
  const symbolic::Domain& domain = *env.domain();
  const Problem& problem = env.problem();

  // 1. The regression traces of the problem's step list.
  auto traces = symbolic::parse_plan(problem.steps);
  if (!traces.ok()) return fail(std::move(r), ExpertStatus::kBadPlan, traces.error().message);
  r.traces = std::move(*traces);
  auto goal = symbolic::Goal::make(domain, problem.goal);
  if (!goal.ok()) return fail(std::move(r), ExpertStatus::kBadPlan, goal.error().message);

  // 2. Each trace in order: skip a leaf that holds, else execute it.
  for (size_t k = 0; k < r.traces.size(); ++k) {
    auto leaf = symbolic::Goal::make(domain, r.traces[k].leaf());
    if (!leaf.ok()) return fail(std::move(r), ExpertStatus::kBadPlan, leaf.error().message);
    if (env.holds(*leaf)) continue;
    if (env.holds(*goal)) {
      return fail(std::move(r), ExpertStatus::kSuboptimal,
                  fmt::format("trace {}: the goal already holds before leaf {}", k,
                              symbolic::format_goal(domain, *leaf)));
    }
    const int trace_index = static_cast<int>(k);
    BeforeActionHook before;
    if (hook) before = [&hook, trace_index](int action) { hook(trace_index, action); };
    const MacroOutcome out = env.execute(*leaf, before);
    r.primitive_actions += out.primitive_actions;
    r.macros += 1;
    if (out.status == MacroStatus::kControllerFailure) {
      return fail(std::move(r), ExpertStatus::kControllerFailure,
                  fmt::format("trace {}: controller failure on {}: {}", k,
                              symbolic::format_goal(domain, *leaf), out.detail));
    }
    if (out.status == MacroStatus::kBadGoal) {
      return fail(std::move(r), ExpertStatus::kBadGoal,
                  fmt::format("trace {}: bad goal {}: {}", k, symbolic::format_goal(domain, *leaf),
                              out.detail));
    }
    if (!env.holds(*leaf)) {
      return fail(std::move(r), ExpertStatus::kLeafNotAchieved,
                  fmt::format("trace {}: {} does not hold after its macro", k,
                              symbolic::format_goal(domain, *leaf)));
    }
  }

  // 3. The final goal must hold.
  if (!env.holds(*goal)) {
    return fail(std::move(r), ExpertStatus::kGoalNotReached,
                fmt::format("the goal {} does not hold after all traces",
                            symbolic::format_goal(domain, *goal)));
  }
  return r;
}

uint64_t attempt_seed(uint64_t base_seed, int attempt) {
  return attempt == 0 ? base_seed : derive_seed(base_seed, "retry", static_cast<uint64_t>(attempt));
}

Result<SolvableInstance> draw_solvable(Env& env, uint64_t base_seed, int max_tries) {
  if (max_tries < 1) return Error{fmt::format("draw_solvable: max_tries {} < 1", max_tries)};
  std::string last_reason;
  for (int t = 0; t < max_tries; ++t) {
    const uint64_t seed = attempt_seed(base_seed, t);
    env.reset(seed);
    const ExpertResult r = run_expert(env);
    if (r.ok()) {
      env.reset(seed);
      return SolvableInstance{.seed = seed,
                              .rejected = t,
                              .expert_actions = r.primitive_actions,
                              .expert_macros = r.macros};
    }
    if (r.status == ExpertStatus::kBadPlan) return Error{"expert: " + r.reason};
    last_reason = r.reason;
  }
  return Error{fmt::format("{}: no expert-solvable instance in {} tries from seed {} (last: {})",
                           env.task().name, max_tries, base_seed, last_reason)};
}

}  // namespace rpn::envs
