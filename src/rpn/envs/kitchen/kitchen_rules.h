#pragma once
// The kitchen's OracleRules (envs/oracle_rules.h): dependencies, preconditions and reachability
// from the domain's rules (docs/decisions.md K-19, K-6, E-13), for any order in
// which a planner takes the ingredients.
//
// A symbolic model of one controller call: a subgoal of 1-2 atoms with exactly one positive On or
// Activated atom (K-6); On(a, b) is applicable when a is graspable, a != b and nothing is on a,
// and moves a from its support onto b; Activated(o) when o is the stove or the sink and is off.
// After it, the state rules apply: on an active stove a cleaned ingredient on its own cookware
// (veggie - pot, fruit - pan) standing on the stove becomes Cooked; an ingredient on an active sink
// becomes Cleaned. A block is reachable iff that call exists and leaves every atom of the block
// true.
//
// Preconditions (the block plus what the call needs; the block is kept, as the preimage labels
// keep it):
//   {Cleaned(i), On(i, sink)}        + Activated(sink)
//   {Cleaned(i), Activated(sink)}    + On(i, sink)
//   {Cooked(i), On(i, cw)}           + Cleaned(i), On(cw, stove), Activated(stove)
//   {Cooked(i), Activated(stove)}    + Cleaned(i), On(i, cw), On(cw, stove)
//   {Cleaned(i)} alone               -> {Cleaned(i), On(i, sink)} if the sink is on, else
//                                       {Cleaned(i), Activated(sink)}
//   {Cooked(i)} alone                -> {Cleaned(i), Cooked(i), On(i, cw)} if the stove is on,
//                                       else {Cleaned(i), Cooked(i), Activated(stove)}
//   other blocks of several atoms    -> the union of those expansions, atom by atom
// A block whose precondition adds nothing unsatisfied is not fixable by a positive goal (e.g.
// something stands on the object to move): empty precondition.
//
// Dependencies ("a after b"; both ways = one call), for ingredient i with cookware cw:
//   Cooked(i) -> Cleaned(i), Cooked(i) -> On(cw, stove);
//   stove off: Cooked(i) <-> Activated(stove), Cooked(i) -> On(i, cw);
//   stove on:  Cooked(i) <-> On(i, cw);
//   sink off:  Cleaned(i) <-> Activated(sink), Cleaned(i) -> On(i, sink);
//   sink on:   Cleaned(i) <-> On(i, sink);
//   On(i, cw) -> Cleaned(i) (cooking needs Cleaned first);
//   On(i, x) -> Cooked(i) for any other support x than the sink and cw (served cooked);
//   On(a, b) -> On(b, c) for every c (a support is placed before anything goes on it).

#include <optional>

#include "rpn/envs/oracle_rules.h"

namespace rpn::envs::kitchen {

class KitchenOracleRules final : public OracleRules {
 public:
  bool depends(const symbolic::Atom& a, const symbolic::Atom& b,
               const symbolic::SymbolicState& state) const override;
  RuleRegression regress(std::span<const symbolic::Atom> focus,
                         const symbolic::SymbolicState& state) const override;

  // The symbolic model of one controller call on `subgoal` (canonical order): the state after
  // it, or nullopt when the controller rejects the subgoal's form (Bad Goal) or its macro is not
  // applicable. Geometry (placements, paths) is not modelled.
  std::optional<symbolic::SymbolicState> after_call(std::span<const symbolic::Atom> subgoal,
                                                    const symbolic::SymbolicState& state) const;
};

// The shared instance (stateless).
const KitchenOracleRules& kitchen_oracle_rules();

}  // namespace rpn::envs::kitchen
