#include "rpn/planning/ground_truth_oracle.h"

#include <algorithm>

#include "rpn/base/check.h"
#include "rpn/symbolic/regression.h"

namespace rpn::planning {

namespace {

bool contains(const std::vector<symbolic::Atom>& sorted, const symbolic::Atom& a) {
  return std::binary_search(sorted.begin(), sorted.end(), a);
}

std::vector<symbolic::Atom> sorted_atoms(std::vector<symbolic::Atom> atoms) {
  std::sort(atoms.begin(), atoms.end());
  atoms.erase(std::unique(atoms.begin(), atoms.end()), atoms.end());
  return atoms;
}

}  // namespace

void GroundTruthOracle::observe(const envs::Env& env) {
  rules_ = env.oracle_rules();
  const envs::Problem& problem = env.problem();
  if (rules_ == nullptr &&
      (problem.steps != steps_ || problem.dependencies != extra_deps_ || trace_rules_.empty())) {
    rebuild(problem);
  }
  state_ = env.symbolic_state();
  RPN_CHECK(static_cast<int>(state_.size()) == domain_->num_cells(),
            "symbolic state has {} cells, the domain {}", state_.size(), domain_->num_cells());
}

void GroundTruthOracle::set(const envs::Problem& problem, symbolic::SymbolicState state,
                            const envs::OracleRules* rules) {
  rules_ = rules;
  if (rules_ == nullptr) rebuild(problem);
  state_ = std::move(state);
  RPN_CHECK(static_cast<int>(state_.size()) == domain_->num_cells(),
            "symbolic state has {} cells, the domain {}", state_.size(), domain_->num_cells());
}

void GroundTruthOracle::rebuild(const envs::Problem& problem) {
  steps_ = problem.steps;
  extra_deps_ = problem.dependencies;
  trace_rules_.clear();
  same_group_.clear();
  auto traces = symbolic::parse_plan(problem.steps);
  RPN_CHECK(traces.ok(), "ground-truth oracle: the task's steps have no regression traces: {}",
            traces.ok() ? "" : traces.error().message);
  // One rule per distinct group; a non-leaf occurrence (with a next level) wins over a leaf one.
  for (const auto& trace : *traces) {
    for (int l = 0; l < trace.num_levels(); ++l) {
      const auto& level = trace.levels[static_cast<size_t>(l)];
      for (const auto& g : level.groups) {
        const auto group = sorted_atoms(g);
        for (const auto& a : group) {
          for (const auto& b : group) {
            if (a != b) same_group_.emplace_back(a, b);
          }
        }
      }
      Rule rule;
      rule.group = sorted_atoms(level.focus_group());
      if (l + 1 < trace.num_levels()) {
        std::vector<symbolic::Atom> next;
        for (const auto& g : trace.levels[static_cast<size_t>(l + 1)].groups) {
          next.insert(next.end(), g.begin(), g.end());
        }
        rule.precondition = sorted_atoms(std::move(next));
        rule.leaf = false;
      }
      auto it = std::find_if(trace_rules_.begin(), trace_rules_.end(),
                             [&](const Rule& r) { return r.group == rule.group; });
      if (it == trace_rules_.end()) {
        trace_rules_.push_back(std::move(rule));
      } else if (it->leaf && !rule.leaf) {
        *it = std::move(rule);
      }
    }
  }
  for (const auto& d : extra_deps_) same_group_.push_back(d);
  std::sort(same_group_.begin(), same_group_.end());
  same_group_.erase(std::unique(same_group_.begin(), same_group_.end()), same_group_.end());
}

bool GroundTruthOracle::holds(const symbolic::Atom& a) const {
  const int cell = domain_->cell(a.entity, a.predicate);
  RPN_CHECK(cell >= 0 && cell < static_cast<int>(state_.size()), "atom outside the state");
  return (state_[static_cast<size_t>(cell)] != 0) == a.value;
}

void GroundTruthOracle::satisfied(std::span<const symbolic::Atom> atoms, std::span<float> p_out) {
  RPN_CHECK(p_out.size() == atoms.size(), "satisfied: {} outputs for {} atoms", p_out.size(),
            atoms.size());
  for (size_t k = 0; k < atoms.size(); ++k) p_out[k] = holds(atoms[k]) ? 1.0f : 0.0f;
}

void GroundTruthOracle::dependency(std::span<const symbolic::Atom> atoms, std::span<float> p_out) {
  const size_t k = atoms.size();
  RPN_CHECK(p_out.size() == k * k, "dependency: {} outputs for {} atoms", p_out.size(), k);
  for (size_t r = 0; r < k; ++r) {
    for (size_t c = 0; c < k; ++c) {
      if (rules_ != nullptr) {
        p_out[r * k + c] = r != c && rules_->depends(atoms[r], atoms[c], state_) ? 1.0f : 0.0f;
        continue;
      }
      const bool dep = r != c && std::binary_search(same_group_.begin(), same_group_.end(),
                                                    std::make_pair(atoms[r], atoms[c]));
      p_out[r * k + c] = dep ? 1.0f : 0.0f;
    }
  }
}

Regression GroundTruthOracle::regress(const symbolic::Goal& focus) {
  const auto& f = focus.atoms();  // canonical order = sorted
  if (rules_ != nullptr) {
    envs::RuleRegression rr = rules_->regress(f, state_);
    Regression out;
    out.p_reachable = rr.reachable ? 1.0f : 0.0f;
    auto pre = symbolic::Goal::make(*domain_, std::move(rr.precondition));
    RPN_CHECK(pre.ok(), "the domain rules' precondition is not a valid goal: {}",
              pre.ok() ? "" : pre.error().message);
    out.precondition = std::move(*pre);
    return out;
  }
  // The rule of this block: exact group first, then a group whose extra atoms hold now.
  const Rule* match = nullptr;
  for (const auto& r : trace_rules_) {
    if (r.group == f) {
      match = &r;
      break;
    }
  }
  if (match == nullptr) {
    for (const auto& r : trace_rules_) {
      const bool superset = std::includes(r.group.begin(), r.group.end(), f.begin(), f.end());
      if (!superset) continue;
      const bool rest_holds = std::all_of(r.group.begin(), r.group.end(), [&](const auto& a) {
        return contains(f, a) || holds(a);
      });
      if (rest_holds) {
        match = &r;
        break;
      }
    }
  }
  Regression out;
  if (match == nullptr) return out;  // unknown block: not reachable, empty precondition
  if (match->leaf) {
    out.p_reachable = 1.0f;
    return out;
  }
  const bool pre_holds = std::all_of(match->precondition.begin(), match->precondition.end(),
                                     [&](const auto& a) { return contains(f, a) || holds(a); });
  out.p_reachable = pre_holds ? 1.0f : 0.0f;
  auto pre = symbolic::Goal::make(*domain_, match->precondition);
  RPN_CHECK(pre.ok(), "trace level is not a valid goal: {}", pre.ok() ? "" : pre.error().message);
  out.precondition = std::move(*pre);
  return out;
}

Result<std::unique_ptr<Planner>> make_oracle_planner(symbolic::DomainPtr domain,
                                                     PlanOptions options) {
  RegressionPlanner::Config config;
  config.name = "oracle";
  config.options = options;
  auto p = RegressionPlanner::create(std::make_unique<GroundTruthOracle>(std::move(domain)),
                                     std::move(config));
  if (!p.ok()) return p.error();
  return std::unique_ptr<Planner>(std::move(*p));
}

}  // namespace rpn::planning
