// Property tests: thousands of random graphs with up to 12 nodes, each routine checked against a
// brute-force definition (all 2^n node subsets for cliques, transitive closure for cycles, the
// greedy characterization for the tie-break).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <vector>

#include "rpn/base/rng.h"
#include "rpn/graph/digraph.h"

namespace rpn::graph {
namespace {

constexpr int kGraphs = 5000;
constexpr int kMaxNodes = 12;

// A random graph whose density varies per graph, so that sparse, dense and mostly-mutual graphs
// all occur.
DiGraph random_graph(Rng& rng, int n) {
  DiGraph g(n);
  const double p_edge = rng.uniform01();
  const double p_mutual = rng.uniform01();
  for (int u = 0; u < n; ++u) {
    for (int v = u + 1; v < n; ++v) {
      if (rng.bernoulli(p_mutual * p_edge)) {
        g.add_edge(u, v);
        g.add_edge(v, u);
      } else if (rng.bernoulli(p_edge * 0.5)) {
        if (rng.bernoulli(0.5)) {
          g.add_edge(u, v);
        } else {
          g.add_edge(v, u);
        }
      }
    }
  }
  return g;
}

// A random DAG: edges only from higher to lower position of a random permutation.
DiGraph random_dag(Rng& rng, int n) {
  const std::vector<int> perm = rng.permutation(n);
  const double p = rng.uniform01();
  DiGraph g(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      if (rng.bernoulli(p)) g.add_edge(perm[i], perm[j]);
    }
  }
  return g;
}

std::vector<uint32_t> mutual_masks(const DiGraph& g) {
  std::vector<uint32_t> m(static_cast<size_t>(g.size()), 0);
  for (int u = 0; u < g.size(); ++u) {
    for (int v = 0; v < g.size(); ++v) {
      if (g.has_mutual_edge(u, v)) m[u] |= 1u << v;
    }
  }
  return m;
}

std::vector<int> members(uint32_t s) {
  std::vector<int> out;
  for (int v = 0; s != 0; ++v, s >>= 1) {
    if (s & 1) out.push_back(v);
  }
  return out;
}

// Every maximal clique of the mutual graph, by checking all 2^n subsets.
std::vector<std::vector<int>> brute_force_cliques(const DiGraph& g) {
  const int n = g.size();
  const std::vector<uint32_t> adj = mutual_masks(g);
  std::vector<std::vector<int>> out;
  for (uint32_t s = 1; s < (1u << n); ++s) {
    bool clique = true;
    for (int v = 0; v < n && clique; ++v) {
      if ((s >> v & 1) && (s & ~(adj[v] | 1u << v)) != 0) clique = false;
    }
    if (!clique) continue;
    bool maximal = true;
    for (int v = 0; v < n && maximal; ++v) {
      if (!(s >> v & 1) && (s & ~adj[v]) == 0) maximal = false;
    }
    if (maximal) out.push_back(members(s));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// reach[u] has bit v iff there is a path u -> ... -> v of length >= 1.
std::vector<uint32_t> transitive_closure(const DiGraph& g) {
  const int n = g.size();
  std::vector<uint32_t> reach(static_cast<size_t>(n), 0);
  for (int u = 0; u < n; ++u) {
    for (int v : g.successors(u)) reach[u] |= 1u << v;
  }
  for (int k = 0; k < n; ++k) {
    for (int u = 0; u < n; ++u) {
      if (reach[u] >> k & 1) reach[u] |= reach[k];
    }
  }
  return reach;
}

bool has_cycle(const DiGraph& g) {
  const std::vector<uint32_t> reach = transitive_closure(g);
  for (int u = 0; u < g.size(); ++u) {
    if (reach[u] >> u & 1) return true;
  }
  return false;
}

std::vector<int> random_keys(Rng& rng, int n) {
  std::vector<int> keys(static_cast<size_t>(n));
  for (int& k : keys) k = static_cast<int>(rng.below(4));  // many ties on purpose
  return keys;
}

// Checks the contract of dependencies_first_order on g: validity, completeness or a true cycle,
// and the greedy tie-break at every position.
void check_order(const DiGraph& g, const std::vector<int>& keys, const TopoResult& r) {
  const int n = g.size();
  auto key = [&](int u) { return keys.empty() ? u : keys[u]; };
  std::vector<uint8_t> done(static_cast<size_t>(n), 0);
  auto ready = [&](int u) {
    if (done[u]) return false;
    for (int v : g.successors(u)) {
      if (!done[v]) return false;
    }
    return true;
  };
  for (int u : r.order) {
    ASSERT_TRUE(u >= 0 && u < n);
    ASSERT_TRUE(ready(u)) << "node " << u << " emitted before a dependency (or twice)";
    // Pinned tie-break: no ready node with a smaller (key, index).
    for (int w = 0; w < n; ++w) {
      if (w != u && ready(w)) {
        ASSERT_FALSE(key(w) < key(u) || (key(w) == key(u) && w < u))
            << "node " << w << " should precede " << u;
      }
    }
    done[u] = 1;
  }
  if (r.status == TopoStatus::kOk) {
    ASSERT_EQ(static_cast<int>(r.order.size()), n);
    ASSERT_FALSE(has_cycle(g));
  } else {
    ASSERT_LT(static_cast<int>(r.order.size()), n);
    ASSERT_TRUE(has_cycle(g));
    // The prefix is maximal: nothing left is ready.
    for (int w = 0; w < n; ++w) ASSERT_FALSE(ready(w)) << "node " << w << " was ready";
  }
}

TEST(GraphProperty, CliquesMatchBruteForce) {
  Rng rng(derive_seed(1, "graph-cliques", 0));
  int total = 0;
  int overlapping = 0;
  for (int t = 0; t < kGraphs; ++t) {
    const int n = static_cast<int>(rng.below(kMaxNodes + 1));
    const DiGraph g = random_graph(rng, n);
    const auto got = maximal_mutual_cliques(g);
    ASSERT_EQ(got, brute_force_cliques(g)) << "graph " << t << " with " << n << " nodes";
    // Every node is in some clique (singletons included).
    std::set<int> covered;
    size_t memberships = 0;
    for (const auto& c : got) {
      covered.insert(c.begin(), c.end());
      memberships += c.size();
    }
    ASSERT_EQ(static_cast<int>(covered.size()), n);
    total += static_cast<int>(got.size());
    overlapping += memberships > covered.size();
  }
  // The generator exercises both regimes.
  EXPECT_GT(total, kGraphs);
  EXPECT_GT(overlapping, kGraphs / 10);
}

TEST(GraphProperty, BlockGraphMatchesDefinition) {
  Rng rng(derive_seed(1, "graph-blocks", 0));
  for (int t = 0; t < kGraphs; ++t) {
    const int n = 1 + static_cast<int>(rng.below(kMaxNodes));
    const DiGraph g = random_graph(rng, n);
    const auto blocks = maximal_mutual_cliques(g);
    const DiGraph h = block_graph(g, blocks);
    ASSERT_EQ(h.size(), static_cast<int>(blocks.size()));
    for (size_t a = 0; a < blocks.size(); ++a) {
      for (size_t b = 0; b < blocks.size(); ++b) {
        bool expected = false;
        if (a != b) {
          for (int r : blocks[a]) {
            for (int c : blocks[b]) expected |= g.has_edge(r, c);
          }
        }
        ASSERT_EQ(h.has_edge(static_cast<int>(a), static_cast<int>(b)), expected);
      }
    }
  }
}

TEST(GraphProperty, OrderOnRandomDagsIsCompleteValidAndPinned) {
  Rng rng(derive_seed(1, "graph-dag", 0));
  for (int t = 0; t < kGraphs; ++t) {
    const int n = static_cast<int>(rng.below(kMaxNodes + 1));
    const DiGraph g = random_dag(rng, n);
    const std::vector<int> keys = rng.bernoulli(0.5) ? random_keys(rng, n) : std::vector<int>{};
    const TopoResult r = dependencies_first_order(g, keys);
    ASSERT_EQ(r.status, TopoStatus::kOk) << "graph " << t;
    check_order(g, keys, r);
    if (HasFatalFailure()) return;
  }
}

TEST(GraphProperty, OrderOnRandomGraphsDetectsCycles) {
  Rng rng(derive_seed(1, "graph-topo", 0));
  int cycles = 0;
  for (int t = 0; t < kGraphs; ++t) {
    const int n = static_cast<int>(rng.below(kMaxNodes + 1));
    const DiGraph g = random_graph(rng, n);
    const std::vector<int> keys = rng.bernoulli(0.5) ? random_keys(rng, n) : std::vector<int>{};
    const TopoResult r = dependencies_first_order(g, keys);
    check_order(g, keys, r);
    if (HasFatalFailure()) return;
    cycles += r.status == TopoStatus::kCycle;
  }
  EXPECT_GT(cycles, kGraphs / 10);
  EXPECT_LT(cycles, kGraphs * 9 / 10);
}

// serialize_blocks against an equivalent algorithm (GR-2..GR-5): components of the mutual graph
// must be complete, and the component graph must be acyclic; then every block follows its
// dependencies and ready blocks go by smallest member.
TEST(GraphProperty, SerializeMatchesTheComponentAlgorithm) {
  Rng rng(derive_seed(1, "graph-serialize", 0));
  int ok = 0;
  for (int t = 0; t < kGraphs; ++t) {
    const int n = static_cast<int>(rng.below(kMaxNodes + 1));
    const DiGraph g = rng.bernoulli(0.5) ? random_graph(rng, n) : random_dag(rng, n);
    const BlockSerialization s = serialize_blocks(g);
    if (n == 0) {
      ASSERT_EQ(s.status, SerializeStatus::kEmpty);
      continue;
    }
    // Components of the mutual graph (closure over mutual edges).
    const std::vector<uint32_t> adj = mutual_masks(g);
    std::vector<uint32_t> comp(static_cast<size_t>(n));
    for (int v = 0; v < n; ++v) {
      uint32_t c = 1u << v;
      for (bool grew = true; grew;) {
        uint32_t next = c;
        for (int u : members(c)) next |= adj[u];
        grew = next != c;
        c = next;
      }
      comp[v] = c;
    }
    bool complete = true;
    for (int v = 0; v < n; ++v) complete &= (comp[v] & ~(adj[v] | 1u << v)) == 0;
    std::set<uint32_t> unique(comp.begin(), comp.end());
    std::vector<std::vector<int>> components;
    for (uint32_t c : unique) components.push_back(members(c));
    std::sort(components.begin(), components.end());
    const bool expect_ok = complete && !has_cycle(block_graph(g, components));
    ASSERT_EQ(s.overlapping_cliques, !complete) << "graph " << t;
    if (!expect_ok) {
      ASSERT_EQ(s.status, SerializeStatus::kCycle) << "graph " << t;
      ASSERT_TRUE(s.blocks.empty());
      continue;
    }
    ++ok;
    ASSERT_EQ(s.status, SerializeStatus::kOk) << "graph " << t;
    // The blocks are the components, dependencies first, ready blocks by smallest member.
    std::vector<std::vector<int>> sorted = s.blocks;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted, components);
    std::vector<uint8_t> done(static_cast<size_t>(n), 0);
    auto ready = [&](const std::vector<int>& block) {
      if (done[block[0]]) return false;
      for (int r : block) {
        for (int c : g.successors(r)) {
          if (!done[c] && std::find(block.begin(), block.end(), c) == block.end()) return false;
        }
      }
      return true;
    };
    for (const auto& block : s.blocks) {
      ASSERT_TRUE(ready(block)) << "graph " << t << ": block before its dependencies";
      for (const auto& other : components) {
        if (other != block && ready(other)) {
          ASSERT_GT(other[0], block[0]) << "graph " << t;
        }
      }
      for (int v : block) done[v] = 1;
    }
  }
  EXPECT_GT(ok, kGraphs / 10);
}

}  // namespace
}  // namespace rpn::graph
