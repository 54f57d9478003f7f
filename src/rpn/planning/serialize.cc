#include "rpn/planning/serialize.h"

#include <fmt/format.h>

#include <algorithm>

#include "rpn/base/check.h"
#include "rpn/graph/digraph.h"

namespace rpn::planning {

Status SerializeOptions::validate() const {
  if (!(satisfied_threshold > 0.0f && satisfied_threshold < 1.0f)) {
    return Error{fmt::format("satisfied threshold {} is not in (0, 1)", satisfied_threshold)};
  }
  if (!(dependency_threshold > 0.0f && dependency_threshold < 1.0f)) {
    return Error{fmt::format("dependency threshold {} is not in (0, 1)", dependency_threshold)};
  }
  return ok_status();
}

std::string_view serialize_cause_name(SerializeCause cause) {
  switch (cause) {
    case SerializeCause::kOk:
      return "ok";
    case SerializeCause::kAllSatisfied:
      return "all satisfied";
    case SerializeCause::kCycle:
      return "cycle";
  }
  return "?";
}

std::string_view tie_break_name(TieBreak t) {
  switch (t) {
    case TieBreak::kLowest: return "lowest";
    case TieBreak::kNetworkx: return "networkx";
    case TieBreak::kHighest: return "highest";
    case TieBreak::kProgress: return "progress";
  }
  return "lowest";
}

std::optional<TieBreak> parse_tie_break(std::string_view name) {
  for (TieBreak t : {TieBreak::kLowest, TieBreak::kNetworkx, TieBreak::kHighest,
                     TieBreak::kProgress}) {
    if (name == tie_break_name(t)) return t;
  }
  return std::nullopt;
}

TieBreak default_tie_break(std::string_view domain) {
  return domain == "kitchen" ? TieBreak::kProgress : TieBreak::kLowest;
}

namespace {

// Blocks over the atoms `nodes` (indices into the goal's atoms): maximal mutual cliques ordered
// dependencies-first, tie key = the block's lowest atom index. Returns false on a cycle (the
// blocks are then left in clique order).
bool ordered_blocks(SubgoalOracle& oracle, const std::vector<symbolic::Atom>& atoms,
                    const std::vector<uint8_t>& satisfied, const std::vector<int>& nodes,
                    float threshold, TieBreak tie_break, std::vector<std::vector<int>>& blocks) {
  const int k = static_cast<int>(nodes.size());
  // Dependency head on every ordered pair of the queried atoms, in one batch: the chosen ones,
  // or all K for kProgress, which also needs which chosen atoms depend on a satisfied one.
  const bool progress = tie_break == TieBreak::kProgress;
  std::vector<symbolic::Atom> queried;
  std::vector<int> row(static_cast<size_t>(k));  // chosen atom r -> its index in `queried`
  if (progress) {
    queried = atoms;
    for (int r = 0; r < k; ++r) row[static_cast<size_t>(r)] = nodes[static_cast<size_t>(r)];
  } else {
    for (int r = 0; r < k; ++r) {
      row[static_cast<size_t>(r)] = r;
      queried.push_back(atoms[static_cast<size_t>(nodes[static_cast<size_t>(r)])]);
    }
  }
  const int q = static_cast<int>(queried.size());
  std::vector<float> p(static_cast<size_t>(q) * q, 0.0f);  // (Q x Q)
  if (q >= 2 && (progress || k >= 2)) oracle.dependency(queried, p);
  graph::DiGraph g(k);
  std::vector<uint8_t> started(static_cast<size_t>(k), 0);  // (K') kProgress only
  for (int r = 0; r < k; ++r) {
    const size_t pr = static_cast<size_t>(row[static_cast<size_t>(r)]) * q;
    for (int c = 0; c < k; ++c) {
      if (r != c && p[pr + row[static_cast<size_t>(c)]] > threshold) g.add_edge(r, c);
    }
    for (int a = 0; progress && a < q; ++a) {
      if (satisfied[static_cast<size_t>(a)] && a != row[static_cast<size_t>(r)] &&
          p[pr + a] > threshold) {
        started[static_cast<size_t>(r)] = 1;
      }
    }
  }
  // Blocks = maximal cliques of the mutual-edge graph; order them dependencies-first.
  const auto cliques = graph::maximal_mutual_cliques(g);
  std::vector<int> tie_key;
  tie_key.reserve(cliques.size());
  for (const auto& c : cliques) {
    RPN_CHECK(!c.empty(), "empty clique");
    tie_key.push_back(tie_break == TieBreak::kHighest ? -*std::max_element(c.begin(), c.end())
                                                      : *std::min_element(c.begin(), c.end()));
  }
  const graph::DiGraph blocks_graph = graph::block_graph(g, cliques);
  if (progress) {
    // Active blocks: those holding a started atom, then every block they depend on (edges point
    // from a block to its dependencies). Inactive blocks sort after every active one.
    const int nb = static_cast<int>(cliques.size());
    std::vector<uint8_t> active(static_cast<size_t>(nb), 0), begun(static_cast<size_t>(nb), 0);
    std::vector<int> stack;
    for (int b = 0; b < nb; ++b) {
      for (int v : cliques[static_cast<size_t>(b)]) {
        if (started[static_cast<size_t>(v)] && !active[static_cast<size_t>(b)]) {
          active[static_cast<size_t>(b)] = begun[static_cast<size_t>(b)] = 1;
          stack.push_back(b);
        }
      }
    }
    while (!stack.empty()) {
      const int b = stack.back();
      stack.pop_back();
      for (int d : blocks_graph.successors(b)) {
        if (!active[static_cast<size_t>(d)]) {
          active[static_cast<size_t>(d)] = 1;
          stack.push_back(d);
        }
      }
    }
    // Started blocks first, then the rest of the active ones, then the others.
    for (int b = 0; b < nb; ++b) {
      if (!begun[static_cast<size_t>(b)]) tie_key[static_cast<size_t>(b)] += k;
      if (!active[static_cast<size_t>(b)]) tie_key[static_cast<size_t>(b)] += k;
    }
  }
  const auto topo = tie_break == TieBreak::kNetworkx
                        ? graph::networkx_dependencies_first_order(blocks_graph)
                        : graph::dependencies_first_order(blocks_graph, tie_key);
  const bool acyclic = topo.status == graph::TopoStatus::kOk;
  blocks.clear();
  auto to_atoms = [&](const std::vector<int>& clique) {
    std::vector<int> b;
    b.reserve(clique.size());
    for (int v : clique) b.push_back(nodes[static_cast<size_t>(v)]);
    std::sort(b.begin(), b.end());
    return b;
  };
  if (acyclic) {
    for (int bi : topo.order) blocks.push_back(to_atoms(cliques[static_cast<size_t>(bi)]));
  } else {
    for (const auto& c : cliques) blocks.push_back(to_atoms(c));
  }
  return acyclic;
}

}  // namespace

Serialization serialize_subgoals(SubgoalOracle& oracle, const symbolic::Goal& goal,
                                 const SerializeOptions& options) {
  Serialization s;
  s.atoms = goal.atoms();
  const int k = static_cast<int>(s.atoms.size());
  // Satisfied head on all K atoms, in one batch.
  std::vector<float> p_sat(static_cast<size_t>(k), 0.0f);  // (K)
  if (k > 0) oracle.satisfied(s.atoms, p_sat);
  s.satisfied.resize(static_cast<size_t>(k));
  for (int i = 0; i < k; ++i) {
    s.satisfied[static_cast<size_t>(i)] =
        p_sat[static_cast<size_t>(i)] > options.satisfied_threshold;
  }
  s.p_satisfied = std::move(p_sat);
  // The atoms the graph is built over: the unsatisfied ones (paper) or all (reference).
  std::vector<int> nodes;
  for (int i = 0; i < k; ++i) {
    if (options.mode == SerializationMode::kReference || !s.satisfied[static_cast<size_t>(i)]) {
      nodes.push_back(i);
    }
  }
  if (nodes.empty()) {
    s.cause = SerializeCause::kAllSatisfied;
    return s;
  }
  if (!ordered_blocks(oracle, s.atoms, s.satisfied, nodes, options.dependency_threshold,
                      options.tie_break, s.blocks)) {
    s.cause = SerializeCause::kCycle;
    return s;
  }
  // The focus: the first block in dependencies-first order with no satisfied member (in the
  // paper mode that is the first block).
  for (size_t b = 0; b < s.blocks.size(); ++b) {
    const bool any_sat = std::any_of(s.blocks[b].begin(), s.blocks[b].end(),
                                     [&](int i) { return s.satisfied[static_cast<size_t>(i)]; });
    if (!any_sat) {
      s.focus_block = static_cast<int>(b);
      break;
    }
  }
  if (s.focus_block < 0) {
    s.cause = SerializeCause::kAllSatisfied;
    return s;
  }
  std::vector<symbolic::Atom> focus_atoms;
  for (int i : s.blocks[static_cast<size_t>(s.focus_block)]) {
    focus_atoms.push_back(s.atoms[static_cast<size_t>(i)]);
  }
  auto focus = symbolic::Goal::make(oracle.domain(), std::move(focus_atoms));
  RPN_CHECK(focus.ok(), "focus block of a valid goal is invalid: {}",
            focus.ok() ? "" : focus.error().message);
  s.focus = std::move(*focus);
  return s;
}

}  // namespace rpn::planning
