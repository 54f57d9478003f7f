#include "rpn/data/labels.h"

#include <algorithm>

#include "rpn/base/check.h"

namespace rpn::data {

StepLabels serialize_trace(const symbolic::Domain& domain, const symbolic::ExtendedTrace& trace,
                           std::span<const std::pair<symbolic::Atom, symbolic::Atom>> external_deps,
                           const symbolic::SymbolicState& state) {
  const int L = trace.num_levels();
  const int P = domain.num_predicates();
  const size_t cells = static_cast<size_t>(domain.num_cells());
  RPN_CHECK(L >= 1, "serialize_trace: a trace has at least one level");
  RPN_CHECK(state.size() == cells, "serialize_trace: state has {} cells, want {}", state.size(),
            cells);

  StepLabels out;
  out.num_levels = L;
  out.goal.assign(static_cast<size_t>(L) * cells, 0);       // (L x E x P)
  out.goal_mask.assign(static_cast<size_t>(L) * cells, 0);  // (L x E x P)
  out.focus.assign(static_cast<size_t>(L) * cells, 0);      // (L x E x P)
  out.reachable.assign(static_cast<size_t>(L), 0);          // (L)
  out.reachable[static_cast<size_t>(L - 1)] = 1;

  const int sw = satisfied_row_width(P);
  const int dw = dependency_row_width(P);
  struct LevelAtom {
    symbolic::Atom atom;
    int group;
  };
  std::vector<LevelAtom> level_atoms;
  for (int ti = 0; ti < L; ++ti) {
    const symbolic::TraceLevel& level = trace.levels[static_cast<size_t>(ti)];
    const size_t base = static_cast<size_t>(ti) * cells;
    const bool leaf_level = ti == L - 1;

    // Goal, mask and focus of the level; one satisfied row per atom.
    level_atoms.clear();
    for (size_t g = 0; g < level.groups.size(); ++g) {
      const bool in_focus = static_cast<int>(g) == level.focus;
      for (const symbolic::Atom& a : level.groups[g]) {
        const size_t c = static_cast<size_t>(domain.cell(a.entity, a.predicate));
        out.goal[base + c] = a.value ? 1 : 0;
        out.goal_mask[base + c] = 1;
        if (in_focus) out.focus[base + c] = 1;
        level_atoms.push_back({a, static_cast<int>(g)});

        const bool holds = (state[c] != 0) == a.value;
        const bool label = level.satisfied[g] != 0 || (leaf_level && in_focus && holds);
        const size_t row = out.satisfied.size();
        out.satisfied.resize(row + static_cast<size_t>(sw), 0);
        int32_t* r = &out.satisfied[row];
        r[0] = ti;
        r[1] = a.entity;
        r[2 + a.predicate] = a.value ? 1 : 0;  // value vector
        r[2 + P + a.predicate] = 1;            // mask vector
        r[2 + 2 * P] = label ? 1 : 0;
      }
    }

    // One dependency row per ordered pair of distinct atoms of the level.
    for (size_t i = 0; i < level_atoms.size(); ++i) {
      for (size_t j = 0; j < level_atoms.size(); ++j) {
        if (i == j) continue;
        const LevelAtom& g1 = level_atoms[i];
        const LevelAtom& g2 = level_atoms[j];
        bool label = g1.group == g2.group;
        if (!label) {
          label = std::any_of(external_deps.begin(), external_deps.end(), [&](const auto& d) {
            return d.first == g1.atom && d.second == g2.atom;
          });
        }
        const size_t row = out.dependency.size();
        out.dependency.resize(row + static_cast<size_t>(dw), 0);
        int32_t* r = &out.dependency[row];
        r[0] = ti;
        r[1] = g1.atom.entity;
        r[2] = g2.atom.entity;
        r[3 + g1.atom.predicate] = g1.atom.value ? 1 : 0;
        r[3 + P + g1.atom.predicate] = 1;
        r[3 + 2 * P + g2.atom.predicate] = g2.atom.value ? 1 : 0;
        r[3 + 3 * P + g2.atom.predicate] = 1;
        r[3 + 4 * P] = label ? 1 : 0;
      }
    }
  }
  return out;
}

}  // namespace rpn::data
