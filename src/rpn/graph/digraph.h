#pragma once
// A small directed graph on nodes 0..n-1 (n is a goal's atom count, typically <= 20), and the
// routines of subgoal serialization (docs/decisions.md E-1, GR-1..GR-5):
//   maximal cliques of the mutual-edge graph -> block DAG -> dependencies-first topological order.
// An edge u -> v means "u depends on v" (v must be achieved before u).
//
// All routines are deterministic: their output depends only on the graph (and the tie keys), never
// on insertion order, and each states its output order below. Node ids out of range are broken
// invariants (RPN_CHECK), not expected outcomes.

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
  // Predecessors (every u with u -> v) in ascending order.
  std::vector<int> predecessors(int v) const;
  // Number of edges (self-loops are never stored).
  int num_edges() const;

 private:
  int n_ = 0;
  std::vector<uint8_t> adj_;  // (n x n) row-major
};

// Maximal cliques of the undirected graph U with u-v iff has_mutual_edge(u, v), isolated nodes
// as singletons. Bron-Kerbosch with Tomita pivoting, O(3^(n/3)) worst case.
// Output order: each clique ascending; cliques in lexicographic order.
std::vector<std::vector<int>> maximal_mutual_cliques(const DiGraph& g);

// The block graph: one node per block, edge A -> B (A != B) iff some r in A, c in B has
// g.has_edge(r, c). Edges inside a block are ignored. O(n^2 + blocks^2) for disjoint blocks
// (overlapping blocks cost one extra factor of the number of blocks a node belongs to).
// Precondition: every member is a node of g.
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
// Equivalently: the order is the lexicographically smallest (by (tie_key, index)) sequence in
// which every node follows its dependencies. Precondition: tie_key is empty or has g.size()
// entries.
TopoResult dependencies_first_order(const DiGraph& g, std::span<const int> tie_key = {});

// The reference's order (docs/decisions.md A-3): networkx 2.8's topological_sort of the block
// graph (Kahn by generations: the nodes nobody depends on, in index order, then each later
// generation in the order its members are released, successors ascending), reversed, which is
// the order the reference walks. Ties thus go to the *highest* block index among independent
// blocks (an edgeless graph gives n-1, ..., 0). A cycle is kCycle with an empty order.
TopoResult networkx_dependencies_first_order(const DiGraph& g);

// ---------------------------------------------------------------------------------------------
// Subgoal serialization in one call (E-1), for the planner.

enum class SerializeStatus : uint8_t {
  kOk,     // blocks holds every node, dependencies first
  kEmpty,  // the graph has no nodes (K = 0): nothing to serialize
  kCycle,  // the block graph is cyclic (this includes overlapping maximal cliques, which always
           // form a 2-cycle); the planner reports it as All Sat with cause "cycle"
};

struct BlockSerialization {
  SerializeStatus status = SerializeStatus::kOk;
  // The maximal mutual cliques, as maximal_mutual_cliques() returns them (lexicographic), for
  // traces and error details. Filled for every status.
  std::vector<std::vector<int>> cliques;
  // kOk: the blocks (each ascending) in dependencies-first order: a block comes only after every
  // block it depends on. Among ready blocks the one with the smallest key goes first, where a
  // block's key is the smallest node_key of its members (node_key empty: the node index). The
  // planner numbers atoms in row-major (entity, predicate) order, so this is E-1's
  // "lowest (entity, predicate) index". Empty unless kOk.
  std::vector<std::vector<int>> blocks;
  // True when two maximal cliques share a node; the status is then always kCycle (the overlap is
  // the cycle's cause), and false whenever the status is kOk.
  bool overlapping_cliques = false;
};

// maximal_mutual_cliques -> block_graph -> dependencies_first_order, with the block key above.
// O(3^(n/3) + n^2 + blocks^2). Precondition: node_key is empty or has g.size() entries.
BlockSerialization serialize_blocks(const DiGraph& g, std::span<const int> node_key = {});

// The index in `blocks` of the first block with no flagged member (flagged[node] != 0), or -1.
// With the paper's variant (E-1) satisfied atoms are dropped before the graph is built and the
// planner takes blocks[0]; the reference's variant passes the predicted-satisfied flags here.
// O(total members). Precondition: flagged covers every member.
int first_unflagged_block(const std::vector<std::vector<int>>& blocks,
                          std::span<const uint8_t> flagged);

}  // namespace rpn::graph
