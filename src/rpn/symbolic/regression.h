#pragma once
// Regression traces from an expert's step list: `parse_plan` (docs/decisions.md D-15).
//
// Input: the task's ordered steps S[0..n-1] (each a list of atoms, S[n-1] is the final goal).
// Output: the execution units in the order the expert runs them (post-order of the recursive
// regression: deepest first, top-level blocks last). Each unit is an *extended trace*: its levels
// from the final-goal level (0) down to the leaf (L-1); per level all goal groups at that level
// (sorted by preimage index), the index of the focused group and, per group, the tracer's
// `satisfied` flag frozen when the snapshot was taken. The leaf block, `levels.back()`'s focus
// group, is what the controller executes next.
//
// Atom order inside a group carries no meaning (docs/decisions.md S2): every group is stored in
// canonical Atom order, and the "alias step" test (a group equal to the previous level's focus)
// compares these canonical lists, i.e. compares groups as sets (docs/decisions.md D-1).

#include <span>
#include <string>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"

namespace rpn::symbolic {

// One level of an extended trace.
struct TraceLevel {
  std::vector<std::vector<Atom>> groups;  // all groups of the level, by preimage index ascending
  int focus = 0;                          // index into groups of the focused (regressed) group
  std::vector<uint8_t> satisfied;         // (groups.size()) tracer flag per group, 0/1

  const std::vector<Atom>& focus_group() const { return groups[static_cast<size_t>(focus)]; }
  int num_atoms() const;
};

// One execution unit (a "snapshot", D-15).
struct ExtendedTrace {
  std::vector<TraceLevel> levels;  // (L) level 0 = final-goal level, L-1 = leaf

  int num_levels() const { return static_cast<int>(levels.size()); }
  // The block the controller executes: the last level's focus group.
  const std::vector<Atom>& leaf() const { return levels.back().focus_group(); }
};

// D-15 exactly: alias marking, the prune rule, grouping by preimage index, post-order
// snapshots with satisfied flags. Errors (one line): an empty step list, an empty step, an atom
// of a step found in two earlier steps (the reference asserts a unique preimage index), a step
// whose atoms carry mixed satisfied flags when it is revisited (asserted in the reference).
// Cost: O(n^2 * a^2) for n steps of at most a atoms, negligible for real tasks.
Result<std::vector<ExtendedTrace>> parse_plan(std::span<const std::vector<Atom>> steps);

// Text form for logs and tests, one level per line:
//   "L0 [Open(door_red)*] [Open(door_blue)] f=1"
// groups in stored (canonical) order, "*" after a group flagged satisfied.
std::string format_trace(const Domain& domain, const ExtendedTrace& trace);

}  // namespace rpn::symbolic
