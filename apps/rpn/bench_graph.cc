// rpn bench graph: subgoal serialization (graph::serialize_blocks: maximal mutual cliques, block
// graph, dependencies-first order) per CPU-second on random dependency graphs of K atoms, the
// sizes the planner sees (kitchen I=6 D=3 goals have 15 atoms).

#include <cstdio>
#include <vector>

#include "commands.h"
#include "flags.h"
#include "rpn/base/rng.h"
#include "rpn/base/timer.h"
#include "rpn/graph/digraph.h"

namespace rpn::cli {

namespace {

// "blocks": what a well-trained dependency head predicts: atoms in random groups, mutual edges
// inside a group, one-way edges from later to earlier groups with probability 0.3 (acyclic).
// "noisy": independent random pairs (p = 0.3), half mutual, a quarter each one-way.
graph::DiGraph random_dependency_graph(Rng& rng, int k, bool noisy) {
  graph::DiGraph g(k);
  std::vector<int> group(static_cast<size_t>(k));
  for (int& x : group) x = static_cast<int>(rng.below(static_cast<uint64_t>(k / 2 + 1)));
  for (int u = 0; u < k; ++u) {
    for (int v = 0; v < k; ++v) {
      if (u == v) continue;
      if (noisy) {
        if (u > v || !rng.bernoulli(0.3)) continue;
        const double r = rng.uniform01();
        if (r < 0.75) g.add_edge(u, v);
        if (r < 0.5 || r >= 0.75) g.add_edge(v, u);
      } else if (group[u] == group[v] || (group[u] > group[v] && rng.bernoulli(0.3))) {
        g.add_edge(u, v);
      }
    }
  }
  return g;
}

}  // namespace

int bench_graph(const Context& ctx) {
  FlagParser parser("bench graph", "[--graphs N]",
                    "serialize_blocks calls per CPU-second on random dependency graphs with\n"
                    "K = 5, 10, 15, 20 atoms: well-formed block structures and noisy graphs.");
  parser.value("graphs", "distinct random graphs per K", "2000");
  const ParsedFlags flags(parser, ctx);
  if (flags.done()) return flags.exit_code();
  int n = 0;
  FlagReader r(*flags);
  if (!r.read("graphs", n, 1, 10'000'000).ok()) return report_error("bench graph", r.error());

  for (const bool noisy : {false, true}) {
    for (int k : {5, 10, 15, 20}) {
      // Random graphs, built outside the timed loop.
      Rng rng(derive_seed(noisy ? 1 : 0, "bench-graph", static_cast<uint64_t>(k)));
      std::vector<graph::DiGraph> gs;
      gs.reserve(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) gs.push_back(random_dependency_graph(rng, k, noisy));
      // Timed: repeat until at least 0.2 CPU-s.
      long long ok = 0;
      long long calls = 0;
      const double t0 = thread_cpu_seconds();
      double elapsed = 0;
      do {
        for (const auto& g : gs) {
          ok += graph::serialize_blocks(g).status == graph::SerializeStatus::kOk;
          ++calls;
        }
        elapsed = thread_cpu_seconds() - t0;
      } while (elapsed < 0.2);
      std::printf("  %-6s K=%-3d %10.0f serializations/cpu-s  (%5.1f us each, %5.1f %% acyclic)\n",
                  noisy ? "noisy" : "blocks", k, static_cast<double>(calls) / elapsed,
                  1e6 * elapsed / static_cast<double>(calls),
                  100.0 * static_cast<double>(ok) / static_cast<double>(calls));
    }
  }
  return kExitOk;
}

}  // namespace rpn::cli
