#include "rpn/planning/planner.h"

#include <fmt/format.h>

#include "rpn/symbolic/goal_text.h"

namespace rpn::planning {

Status PlanOptions::validate() const {
  if (max_depth < 1 || max_depth > 1000) {
    return Error{fmt::format("max depth {} is not in [1, 1000]", max_depth)};
  }
  if (max_precondition_atoms < 1 || max_precondition_atoms > 100000) {
    return Error{fmt::format("max precondition atoms {} is not in [1, 100000]",
                             max_precondition_atoms)};
  }
  if (!(reachable_threshold > 0.0f && reachable_threshold < 1.0f)) {
    return Error{fmt::format("reachable threshold {} is not in (0, 1)", reachable_threshold)};
  }
  return serialize.validate();
}

std::string_view plan_status_name(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSubgoal:
      return "subgoal";
    case PlanStatus::kAllSat:
      return "All Sat";
    case PlanStatus::kNoPrec:
      return "No Prec";
    case PlanStatus::kMaxIter:
      return "Max Iter";
  }
  return "?";
}

Result<std::unique_ptr<RegressionPlanner>> RegressionPlanner::create(
    std::unique_ptr<SubgoalOracle> oracle, Config config) {
  if (oracle == nullptr) return Error{"planner: no oracle"};
  RPN_RETURN_IF_ERROR(config.options.validate());
  if (config.use_focus_head && !oracle->has_focus_head()) {
    return Error{"planner: the focus-head (RP-only) planner needs a model with a focus head"};
  }
  return std::unique_ptr<RegressionPlanner>(
      new RegressionPlanner(std::move(oracle), std::move(config)));
}

PlanResult RegressionPlanner::plan(const envs::Env& env, const symbolic::Goal& goal) {
  oracle_->observe(env);
  return plan_observed(goal);
}

PlanResult RegressionPlanner::plan_observed(const symbolic::Goal& goal) {
  const PlanOptions& opt = config_.options;
  PlanResult result;
  symbolic::Goal curr = goal;
  for (int depth = 0; depth < opt.max_depth; ++depth) {
    PlanRound& round = result.trace.emplace_back();
    round.depth = depth;
    round.goal = curr;
    // 1. An empty goal: the previous precondition prediction was all Null.
    if (curr.empty()) {
      result.status = PlanStatus::kNoPrec;
      result.detail = fmt::format("empty precondition at depth {}", depth);
      return result;
    }
    // 2. The focus block: serialization (RPN) or the focus head (RP-only).
    if (config_.use_focus_head) {
      round.focus = oracle_->predict_focus(curr);
    } else {
      round.serialization = serialize_subgoals(*oracle_, curr, opt.serialize);
      if (!round.serialization.ok()) {
        result.status = PlanStatus::kAllSat;
        result.detail = std::string(serialize_cause_name(round.serialization.cause));
        return result;
      }
      round.focus = round.serialization.focus;
    }
    // 3. Precondition and reachability of the focus block.
    Regression reg = oracle_->regress(round.focus);
    round.regressed = true;
    round.p_reachable = reg.p_reachable;
    round.reachable = reg.p_reachable > opt.reachable_threshold;
    round.precondition = std::move(reg.precondition);
    // 4. Reachable: the focus block itself is the subgoal.
    if (round.reachable) {
      result.status = PlanStatus::kSubgoal;
      result.subgoal = round.focus;
      return result;
    }
    // 5. Otherwise regress to the precondition, unless it is too large to serialize.
    if (static_cast<int>(round.precondition.size()) > opt.max_precondition_atoms) {
      result.status = PlanStatus::kNoPrec;
      result.detail = fmt::format("precondition of {} atoms at depth {} (limit {})",
                                  round.precondition.size(), depth, opt.max_precondition_atoms);
      return result;
    }
    curr = round.precondition;
  }
  result.status = PlanStatus::kMaxIter;
  result.detail = fmt::format("depth {} reached", opt.max_depth);
  return result;
}

std::string format_plan(const symbolic::Domain& domain, const PlanResult& result) {
  auto goal_text = [&](const symbolic::Goal& g) {
    return g.empty() ? std::string("(empty)") : symbolic::format_goal(domain, g);
  };
  std::string out;
  for (const auto& r : result.trace) {
    out += fmt::format("  depth {}: goal {}\n", r.depth, goal_text(r.goal));
    const auto& s = r.serialization;
    if (!s.atoms.empty()) {
      std::string sat;
      for (size_t i = 0; i < s.atoms.size(); ++i) {
        if (s.satisfied[i])
          sat += (sat.empty() ? "" : " & ") + symbolic::format_atom(domain, s.atoms[i]);
      }
      if (!sat.empty()) out += fmt::format("    satisfied: {}\n", sat);
      std::string blocks;
      for (size_t b = 0; b < s.blocks.size(); ++b) {
        std::string block;
        for (int i : s.blocks[b]) {
          block += (block.empty() ? "" : " & ") +
                   symbolic::format_atom(domain, s.atoms[static_cast<size_t>(i)]);
        }
        blocks += fmt::format("{}[{}]{}", b == 0 ? "" : " ", block,
                              static_cast<int>(b) == s.focus_block ? "*" : "");
      }
      if (!blocks.empty())
        out += fmt::format("    blocks (dependencies first, * = focus): {}\n", blocks);
      if (!s.ok()) out += fmt::format("    serialization: {}\n", serialize_cause_name(s.cause));
    }
    if (r.regressed) {
      out += fmt::format("    focus {}: p(reachable) {:.3f} -> {}\n", goal_text(r.focus),
                         r.p_reachable, r.reachable ? "reachable" : "not reachable");
      if (!r.reachable) out += fmt::format("    precondition {}\n", goal_text(r.precondition));
    }
  }
  out += fmt::format("  result: {}", plan_status_name(result.status));
  if (result.status == PlanStatus::kSubgoal) {
    out += fmt::format(" {}", goal_text(result.subgoal));
  } else if (!result.detail.empty()) {
    out += fmt::format(" ({})", result.detail);
  }
  out += "\n";
  return out;
}

}  // namespace rpn::planning
