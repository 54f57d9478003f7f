#pragma once
// A small directed graph on nodes 0..n-1 (n is a goal's atom count, typically <= 20), and the
// routines of subgoal serialization (learning.md L1 and section 6):
//   maximal cliques of the mutual-edge graph -> block DAG -> dependencies-first topological order.
// An edge u -> v means "u depends on v" (v must be achieved before u).

#include <cstdint>
#include <span>
#include <vector>

namespace rpn::graph {

class DiGraph {
 public:
  explicit DiGraph(int n = 0);
  int size() const { return n_; }
  void add_edge(int from, int to);  // idempotent; self-loops are ignored
  bool has_edge(int from, int to) const;
  // Both u -> v and v -> u.
  bool has_mutual_edge(int u, int v) const { return has_edge(u, v) && has_edge(v, u); }
  // Successors in ascending order.
  std::vector<int> successors(int u) const;

 private:
  int n_ = 0;
  std::vector<uint8_t> adj_;  // (n x n) row-major
};

// Maximal cliques of the undirected graph U with u-v iff has_mutual_edge(u, v), isolated nodes
// as singletons. Bron-Kerbosch with Tomita pivoting, O(3^(n/3)) worst case.
// Output order: each clique ascending; cliques in lexicographic order.
std::vector<std::vector<int>> maximal_mutual_cliques(const DiGraph& g);

// The block graph: one node per block, edge A -> B (A != B) iff some r in A, c in B has
// g.has_edge(r, c). Edges inside a block are ignored. O(n^2 + blocks^2).
DiGraph block_graph(const DiGraph& g, const std::vector<std::vector<int>>& blocks);

enum class TopoStatus : uint8_t { kOk, kCycle };

struct TopoResult {
  TopoStatus status = TopoStatus::kOk;
  std::vector<int> order;  // all nodes when kOk; the nodes emitted before the cycle otherwise
};

// Dependencies-first topological order: u is emitted only after every v with u -> v. Among the
// ready nodes the one with the smallest tie_key[u] goes first (ties: smaller index); an empty
// tie_key means the node index. Kahn's algorithm, O(n^2). A cycle is reported as kCycle, never
// thrown.
TopoResult dependencies_first_order(const DiGraph& g, std::span<const int> tie_key = {});

}  // namespace rpn::graph
