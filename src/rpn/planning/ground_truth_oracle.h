#pragma once
// The ground-truth SubgoalOracle: answers from the env's symbolic state and the task's known
// structure, i.e. the regression traces of parse_plan (D-15) on the problem's steps.
// With it RPN planning solves essentially every expert-solvable instance, which validates the
// planner and the controllers and gives the upper-bound ("oracle") row of the results.
//
// Answers (docs/decisions.md E-4):
//   satisfied(a)    the atom holds in env.symbolic_state() (an atom on a missing object does
//                   not, G-7);
//   dependency(a,b) a and b lie in the same group at some level of some trace, or (a, b) is
//                   one of the problem's extra dependency pairs (G-15: in the grid a
//                   dependency label just means "same block");
//   regress(F)      the trace rule of F: a group G of some trace level with F a subset of G and
//                   every atom of G \ F true now (the paper's serializer drops satisfied atoms, so
//                   F can be a part of G; an exact match is preferred). The precondition is the
//                   whole next level of that trace (all its groups, as the preimage labels are),
//                   empty for a leaf. F is reachable iff it is a leaf, or every atom of the
//                   precondition outside F holds now ("the controller's macro accepts the block
//                   and its preconditions hold now"). A block matching no rule is not reachable
//                   and has an empty precondition, so the planner reports No Prec.
// With domain rules (Env::oracle_rules(), envs/oracle_rules.h; the kitchen) dependency and regress
// come from the rules on the current state instead of the traces, and satisfied stays the
// symbolic state (docs/decisions.md E-13). The traces are then not built.

#include <vector>

#include "rpn/planning/oracle.h"
#include "rpn/planning/planner.h"
#include "rpn/symbolic/goal.h"

namespace rpn::planning {

class GroundTruthOracle final : public SubgoalOracle {
 public:
  explicit GroundTruthOracle(symbolic::DomainPtr domain) : domain_(std::move(domain)) {}

  const symbolic::Domain& domain() const override { return *domain_; }
  // Reads the symbolic state, and rebuilds the trace rules when the problem changed.
  // Throws InvariantError if the env's problem has no valid regression traces (a task bug).
  void observe(const envs::Env& env) override;
  void satisfied(std::span<const symbolic::Atom> atoms, std::span<float> p_out) override;
  void dependency(std::span<const symbolic::Atom> atoms, std::span<float> p_out) override;
  Regression regress(const symbolic::Goal& focus) override;

  // For tests: set the problem, the state and (optionally) the domain rules directly. `rules`
  // must outlive the oracle's use of it.
  void set(const envs::Problem& problem, symbolic::SymbolicState state,
           const envs::OracleRules* rules = nullptr);

 private:
  struct Rule {
    std::vector<symbolic::Atom> group;         // canonical order
    std::vector<symbolic::Atom> precondition;  // next level's atoms, canonical; empty = leaf
    bool leaf = true;
  };
  void rebuild(const envs::Problem& problem);
  bool holds(const symbolic::Atom& a) const;

  symbolic::DomainPtr domain_;
  const envs::OracleRules* rules_ = nullptr;        // the env's, or null: answer from traces
  symbolic::SymbolicState state_;                   // (E x P)
  std::vector<std::vector<symbolic::Atom>> steps_;  // the problem the rules were built from
  std::vector<std::pair<symbolic::Atom, symbolic::Atom>> extra_deps_;
  std::vector<Rule> trace_rules_;
  std::vector<std::pair<symbolic::Atom, symbolic::Atom>> same_group_;  // ordered pairs, sorted
};

// The "oracle" planner: RegressionPlanner over a GroundTruthOracle, named "oracle".
Result<std::unique_ptr<Planner>> make_oracle_planner(symbolic::DomainPtr domain,
                                                     PlanOptions options = {});

}  // namespace rpn::planning
