#pragma once
// OracleRules: a domain's own answers to the ground-truth oracle's questions about dependencies,
// preconditions and reachability (planning/ground_truth_oracle.h), computed from the domain's
// rules (predicates, how the state follows from the scene, what each controller macro needs and
// what it causes) instead of from the expert's regression traces.
//
// A domain supplies them through Env::oracle_rules() when its traces are not a model of the
// domain: the kitchen's traces follow the expert's ingredient order (the first ingredient is
// cleaned by activating the sink, later ones by being put on the active sink), so a planner that
// takes the ingredients in another order meets states the traces never describe
// (docs/decisions.md E-13). A domain without rules (the grid) is answered from its traces.
//
// Stateless apart from the domain: every answer is a function of the atoms and the symbolic state
// passed in. Implementations must be safe to call from several threads at once.

#include <span>
#include <vector>

#include "rpn/symbolic/goal.h"

namespace rpn::envs {

// The answer for one focus block.
struct RuleRegression {
  // The goal to regress to when the block is not reachable: the block itself plus the atoms that
  // must hold before one controller call can achieve it. Empty when no positive goal makes the
  // block reachable (the planner then reports No Prec). Canonical order, no duplicates.
  std::vector<symbolic::Atom> precondition;
  // One controller call from `state`, on the block as its subgoal, makes every atom of the block
  // hold (by the domain's symbolic rules; geometry can still fail it as a Controller failure).
  bool reachable = false;
};

class OracleRules {
 public:
  virtual ~OracleRules() = default;

  // Whether `a` depends on `b` in `state`: `b` must be achieved before `a`, or (when both ways)
  // the two are achieved by the same controller call. Precondition: a != b.
  virtual bool depends(const symbolic::Atom& a, const symbolic::Atom& b,
                       const symbolic::SymbolicState& state) const = 0;

  // Precondition and reachability of a focus block (non-empty, canonical order) in `state`.
  virtual RuleRegression regress(std::span<const symbolic::Atom> focus,
                                 const symbolic::SymbolicState& state) const = 0;
};

}  // namespace rpn::envs
