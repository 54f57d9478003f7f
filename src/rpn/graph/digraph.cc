#include "rpn/graph/digraph.h"

#include <algorithm>
#include <bit>
#include <limits>
#include <utility>

#include "rpn/base/check.h"

namespace rpn::graph {

DiGraph::DiGraph(int n) : n_(n) {
  RPN_CHECK(n >= 0, "DiGraph: negative size {}", n);
  adj_.assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0);
}

void DiGraph::add_edge(int from, int to) {
  RPN_CHECK(from >= 0 && from < n_ && to >= 0 && to < n_, "DiGraph: edge {} -> {} outside 0..{}",
            from, to, n_ - 1);
  if (from == to) return;
  adj_[static_cast<size_t>(from) * n_ + to] = 1;
}

bool DiGraph::has_edge(int from, int to) const {
  RPN_CHECK(from >= 0 && from < n_ && to >= 0 && to < n_, "DiGraph: edge {} -> {} outside 0..{}",
            from, to, n_ - 1);
  return adj_[static_cast<size_t>(from) * n_ + to] != 0;
}

std::vector<int> DiGraph::successors(int u) const {
  RPN_CHECK(u >= 0 && u < n_, "DiGraph: node {} outside 0..{}", u, n_ - 1);
  std::vector<int> out;
  for (int v = 0; v < n_; ++v) {
    if (adj_[static_cast<size_t>(u) * n_ + v] != 0) out.push_back(v);
  }
  return out;
}

std::vector<int> DiGraph::predecessors(int v) const {
  RPN_CHECK(v >= 0 && v < n_, "DiGraph: node {} outside 0..{}", v, n_ - 1);
  std::vector<int> out;
  for (int u = 0; u < n_; ++u) {
    if (adj_[static_cast<size_t>(u) * n_ + v] != 0) out.push_back(u);
  }
  return out;
}

int DiGraph::num_edges() const {
  return static_cast<int>(std::count(adj_.begin(), adj_.end(), uint8_t{1}));
}

namespace {

// A fixed-size set of nodes 0..n-1 as 64-bit words (n is small; any n works).
class NodeSet {
 public:
  explicit NodeSet(int n) : words_((static_cast<size_t>(n) + 63) / 64, 0) {}
  void insert(int v) { words_[v >> 6] |= uint64_t{1} << (v & 63); }
  void erase(int v) { words_[v >> 6] &= ~(uint64_t{1} << (v & 63)); }
  bool contains(int v) const { return ((words_[v >> 6] >> (v & 63)) & 1) != 0; }
  bool empty() const {
    return std::all_of(words_.begin(), words_.end(), [](uint64_t w) { return w == 0; });
  }
  NodeSet intersect(const NodeSet& o) const {
    NodeSet r = *this;
    for (size_t i = 0; i < words_.size(); ++i) r.words_[i] &= o.words_[i];
    return r;
  }
  NodeSet minus(const NodeSet& o) const {
    NodeSet r = *this;
    for (size_t i = 0; i < words_.size(); ++i) r.words_[i] &= ~o.words_[i];
    return r;
  }
  NodeSet unite(const NodeSet& o) const {
    NodeSet r = *this;
    for (size_t i = 0; i < words_.size(); ++i) r.words_[i] |= o.words_[i];
    return r;
  }
  int count() const {
    int c = 0;
    for (uint64_t w : words_) c += std::popcount(w);
    return c;
  }
  // Members in ascending order.
  template <typename F>
  void for_each(F&& f) const {
    for (size_t i = 0; i < words_.size(); ++i) {
      uint64_t w = words_[i];
      while (w != 0) {
        f(static_cast<int>(i * 64) + std::countr_zero(w));
        w &= w - 1;
      }
    }
  }

 private:
  std::vector<uint64_t> words_;
};

// Bron-Kerbosch with Tomita pivoting: reports every maximal clique R + (subset of P) that avoids
// X. The pivot u in P u X maximises |P n N(u)| (smallest index on ties), so only P \ N(u) is
// branched on.
class CliqueFinder {
 public:
  explicit CliqueFinder(const DiGraph& g) : n_(g.size()) {
    neighbours_.assign(static_cast<size_t>(n_), NodeSet(n_));
    for (int u = 0; u < n_; ++u) {
      for (int v = u + 1; v < n_; ++v) {
        if (g.has_mutual_edge(u, v)) {
          neighbours_[u].insert(v);
          neighbours_[v].insert(u);
        }
      }
    }
  }

  std::vector<std::vector<int>> run() {
    NodeSet all(n_);
    for (int v = 0; v < n_; ++v) all.insert(v);
    std::vector<int> r;
    expand(r, all, NodeSet(n_));
    for (auto& c : cliques_) std::sort(c.begin(), c.end());
    std::sort(cliques_.begin(), cliques_.end());
    return std::move(cliques_);
  }

 private:
  void expand(std::vector<int>& r, NodeSet p, NodeSet x) {
    if (p.empty()) {
      if (x.empty() && !r.empty()) cliques_.push_back(r);
      return;
    }
    // Pivot choice.
    int pivot = -1;
    int best = -1;
    p.unite(x).for_each([&](int u) {
      const int c = p.intersect(neighbours_[u]).count();
      if (c > best) {
        best = c;
        pivot = u;
      }
    });
    // Branch on every candidate that is not a pivot neighbour.
    const NodeSet branch = p.minus(neighbours_[pivot]);
    branch.for_each([&](int v) {
      r.push_back(v);
      expand(r, p.intersect(neighbours_[v]), x.intersect(neighbours_[v]));
      r.pop_back();
      p.erase(v);
      x.insert(v);
    });
  }

  int n_;
  std::vector<NodeSet> neighbours_;
  std::vector<std::vector<int>> cliques_;
};

}  // namespace

std::vector<std::vector<int>> maximal_mutual_cliques(const DiGraph& g) {
  if (g.size() == 0) return {};
  return CliqueFinder(g).run();
}

DiGraph block_graph(const DiGraph& g, const std::vector<std::vector<int>>& blocks) {
  const int n = g.size();
  const int num_blocks = static_cast<int>(blocks.size());
  // Which blocks each node belongs to.
  std::vector<std::vector<int>> member_of(static_cast<size_t>(n));
  for (int b = 0; b < num_blocks; ++b) {
    for (int v : blocks[b]) {
      RPN_CHECK(v >= 0 && v < n, "block_graph: block {} has node {} outside 0..{}", b, v, n - 1);
      if (member_of[v].empty() || member_of[v].back() != b) member_of[v].push_back(b);
    }
  }
  // Every edge r -> c links each block of r to each other block of c.
  DiGraph h(num_blocks);
  for (int r = 0; r < n; ++r) {
    if (member_of[r].empty()) continue;
    for (int c = 0; c < n; ++c) {
      if (member_of[c].empty() || !g.has_edge(r, c)) continue;
      for (int a : member_of[r]) {
        for (int b : member_of[c]) h.add_edge(a, b);  // a == b is ignored (inside a block)
      }
    }
  }
  return h;
}

TopoResult networkx_dependencies_first_order(const DiGraph& g) {
  const int n = g.size();
  // indegree[v]: the nodes that depend on v (edges u -> v).
  std::vector<int> indegree(static_cast<size_t>(n), 0);
  for (int v = 0; v < n; ++v) indegree[v] = static_cast<int>(g.predecessors(v).size());
  std::vector<int> generation;
  for (int v = 0; v < n; ++v) {
    if (indegree[v] == 0) generation.push_back(v);
  }
  // networkx 2.8 topological_sort: generations in discovery order, dependents first.
  std::vector<int> order;
  order.reserve(static_cast<size_t>(n));
  while (!generation.empty()) {
    std::vector<int> next;
    for (int u : generation) {
      order.push_back(u);
      for (int v : g.successors(u)) {
        if (--indegree[v] == 0) next.push_back(v);
      }
    }
    generation = std::move(next);
  }
  TopoResult result;
  if (static_cast<int>(order.size()) < n) {
    result.status = TopoStatus::kCycle;
    return result;  // no order on a cycle (the reference's sort fails as a whole)
  }
  result.order.assign(order.rbegin(), order.rend());  // the caller's walk: reversed
  return result;
}

TopoResult dependencies_first_order(const DiGraph& g, std::span<const int> tie_key) {
  const int n = g.size();
  RPN_CHECK(tie_key.empty() || static_cast<int>(tie_key.size()) == n,
            "dependencies_first_order: {} tie keys for {} nodes", tie_key.size(), n);
  auto key = [&](int u) { return tie_key.empty() ? u : tie_key[u]; };

  // waiting[u]: dependencies of u not yet emitted (u's out-degree at the start).
  std::vector<int> waiting(static_cast<size_t>(n), 0);
  for (int u = 0; u < n; ++u) waiting[u] = static_cast<int>(g.successors(u).size());
  std::vector<uint8_t> emitted(static_cast<size_t>(n), 0);

  TopoResult result;
  result.order.reserve(static_cast<size_t>(n));
  for (int step = 0; step < n; ++step) {
    // The ready node with the smallest (key, index).
    int next = -1;
    for (int u = 0; u < n; ++u) {
      if (emitted[u] || waiting[u] != 0) continue;
      if (next < 0 || key(u) < key(next)) next = u;
    }
    if (next < 0) {
      result.status = TopoStatus::kCycle;
      return result;
    }
    // Emit it and release the nodes that depend on it.
    emitted[next] = 1;
    result.order.push_back(next);
    for (int u : g.predecessors(next)) --waiting[u];
  }
  return result;
}

BlockSerialization serialize_blocks(const DiGraph& g, std::span<const int> node_key) {
  const int n = g.size();
  RPN_CHECK(node_key.empty() || static_cast<int>(node_key.size()) == n,
            "serialize_blocks: {} node keys for {} nodes", node_key.size(), n);
  BlockSerialization s;
  if (n == 0) {
    s.status = SerializeStatus::kEmpty;
    return s;
  }
  s.cliques = maximal_mutual_cliques(g);

  // Overlap check (a node in two cliques); the block graph then always has a 2-cycle.
  std::vector<int> times(static_cast<size_t>(n), 0);
  for (const auto& c : s.cliques) {
    for (int v : c) s.overlapping_cliques |= ++times[v] > 1;
  }

  // Block keys: the smallest member key.
  std::vector<int> block_key;
  block_key.reserve(s.cliques.size());
  for (const auto& c : s.cliques) {
    int k = std::numeric_limits<int>::max();
    for (int v : c) k = std::min(k, node_key.empty() ? v : node_key[v]);
    block_key.push_back(k);
  }

  const DiGraph h = block_graph(g, s.cliques);
  TopoResult topo = dependencies_first_order(h, block_key);
  if (topo.status == TopoStatus::kCycle) {
    RPN_CHECK(topo.order.size() < s.cliques.size(), "serialize_blocks: cycle with full order");
    s.status = SerializeStatus::kCycle;
    return s;
  }
  RPN_CHECK(!s.overlapping_cliques, "serialize_blocks: overlapping cliques without a cycle");
  s.blocks.reserve(topo.order.size());
  for (int b : topo.order) s.blocks.push_back(s.cliques[b]);
  return s;
}

int first_unflagged_block(const std::vector<std::vector<int>>& blocks,
                          std::span<const uint8_t> flagged) {
  for (size_t b = 0; b < blocks.size(); ++b) {
    bool any = false;
    for (int v : blocks[b]) {
      RPN_CHECK(v >= 0 && static_cast<size_t>(v) < flagged.size(),
                "first_unflagged_block: node {} without a flag ({} flags)", v, flagged.size());
      any |= flagged[v] != 0;
    }
    if (!any) return static_cast<int>(b);
  }
  return -1;
}

}  // namespace rpn::graph
