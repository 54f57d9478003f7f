#pragma once
// Label rows of one recorded step from the extended trace being executed (docs/decisions.md
// D-16): goal / mask / focus per level, reachable only at the leaf, one satisfied row
// per atom per level, one dependency row per ordered pair of distinct atoms of a level. No dummy
// dependency row: a step whose levels all have fewer than two atoms has Q = 0 rows.

#include <span>
#include <utility>
#include <vector>

#include "rpn/data/records.h"
#include "rpn/symbolic/domain.h"
#include "rpn/symbolic/goal.h"
#include "rpn/symbolic/regression.h"

namespace rpn::data {

// Row widths for P predicates.
inline int satisfied_row_width(int num_predicates) { return 3 + 2 * num_predicates; }
inline int dependency_row_width(int num_predicates) { return 4 + 4 * num_predicates; }

// `state` is the (E x P) symbolic state at recording time (the reference reads the live env).
//
// Atoms of a level are enumerated group by group (groups in stored order, atoms in canonical
// order); satisfied rows follow that order and dependency rows are the ordered pairs (i, j),
// i != j, of that enumeration in row-major order, level by level.
// * satisfied label = the group's tracer flag OR (level == L-1 AND the atom is in the focus group
//   AND it holds in `state`) (the rec_success rule);
// * dependency label = same group OR (g1, g2) listed in `external_deps` ("g1 depends on g2").
StepLabels serialize_trace(const symbolic::Domain& domain, const symbolic::ExtendedTrace& trace,
                           std::span<const std::pair<symbolic::Atom, symbolic::Atom>> external_deps,
                           const symbolic::SymbolicState& state);

}  // namespace rpn::data
