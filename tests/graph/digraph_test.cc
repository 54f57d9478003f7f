// Worked examples for the graph routines of subgoal serialization (docs/decisions.md
// E-1, GR-1..GR-5): edges, maximal mutual cliques, the block graph, the dependencies-first order
// with its tie-break, and serialize_blocks.

#include "rpn/graph/digraph.h"

#include <gtest/gtest.h>

#include <vector>

#include "rpn/base/check.h"

namespace rpn::graph {
namespace {

using Blocks = std::vector<std::vector<int>>;

DiGraph make(int n, const std::vector<std::pair<int, int>>& edges) {
  DiGraph g(n);
  for (auto [u, v] : edges) g.add_edge(u, v);
  return g;
}

TEST(DiGraph, EdgesAreIdempotentAndSelfLoopsIgnored) {
  DiGraph g(3);
  g.add_edge(0, 1);
  g.add_edge(0, 1);
  g.add_edge(2, 2);
  g.add_edge(2, 0);
  EXPECT_TRUE(g.has_edge(0, 1));
  EXPECT_FALSE(g.has_edge(1, 0));
  EXPECT_FALSE(g.has_edge(2, 2));
  EXPECT_FALSE(g.has_mutual_edge(0, 1));
  g.add_edge(1, 0);
  EXPECT_TRUE(g.has_mutual_edge(0, 1));
  EXPECT_TRUE(g.has_mutual_edge(1, 0));
  EXPECT_EQ(g.num_edges(), 3);
  EXPECT_EQ(g.successors(0), (std::vector<int>{1}));
  EXPECT_EQ(g.successors(2), (std::vector<int>{0}));
  EXPECT_EQ(g.predecessors(0), (std::vector<int>{1, 2}));
  EXPECT_TRUE(g.successors(1) == (std::vector<int>{0}));
}

TEST(DiGraph, OutOfRangeNodesAreInvariantErrors) {
  DiGraph g(2);
  EXPECT_THROW(g.add_edge(0, 2), InvariantError);
  EXPECT_THROW(g.add_edge(-1, 0), InvariantError);
  EXPECT_THROW((void)g.has_edge(2, 0), InvariantError);
  EXPECT_THROW((void)g.successors(5), InvariantError);
  EXPECT_THROW(DiGraph(-1), InvariantError);
}

TEST(Cliques, EmptyGraphHasNone) { EXPECT_TRUE(maximal_mutual_cliques(DiGraph(0)).empty()); }

TEST(Cliques, IsolatedNodesAreSingletons) {
  EXPECT_EQ(maximal_mutual_cliques(DiGraph(3)), (Blocks{{0}, {1}, {2}}));
}

TEST(Cliques, OneWayEdgesDoNotJoinABlock) {
  // 0 -> 1 only: two singletons.
  EXPECT_EQ(maximal_mutual_cliques(make(2, {{0, 1}})), (Blocks{{0}, {1}}));
}

TEST(Cliques, MutualTriangleAndSingleton) {
  // 1 <-> 2 <-> 3 <-> 1, node 0 alone, plus one-way edges that must not matter.
  const DiGraph g = make(4, {{1, 2}, {2, 1}, {2, 3}, {3, 2}, {1, 3}, {3, 1}, {0, 1}, {2, 0}});
  EXPECT_EQ(maximal_mutual_cliques(g), (Blocks{{0}, {1, 2, 3}}));
}

TEST(Cliques, OverlappingCliquesAreAllReported) {
  // Path 0 - 1 - 2 in the mutual graph: maximal cliques {0,1} and {1,2} share node 1.
  const DiGraph g = make(3, {{0, 1}, {1, 0}, {1, 2}, {2, 1}});
  EXPECT_EQ(maximal_mutual_cliques(g), (Blocks{{0, 1}, {1, 2}}));
}

TEST(Cliques, OutputIsLexicographic) {
  // Two disjoint mutual pairs whose smaller members are not in index order of insertion:
  // {3,4} and {0,5}, plus singletons 1, 2.
  const DiGraph g = make(6, {{4, 3}, {3, 4}, {5, 0}, {0, 5}});
  EXPECT_EQ(maximal_mutual_cliques(g), (Blocks{{0, 5}, {1}, {2}, {3, 4}}));
}

TEST(BlockGraph, EdgesBetweenBlocksOnly) {
  // Blocks {0,1} and {2}: 0 <-> 1 is inside a block; 1 -> 2 links the blocks.
  const DiGraph g = make(3, {{0, 1}, {1, 0}, {1, 2}});
  const DiGraph h = block_graph(g, {{0, 1}, {2}});
  ASSERT_EQ(h.size(), 2);
  EXPECT_TRUE(h.has_edge(0, 1));
  EXPECT_FALSE(h.has_edge(1, 0));
  EXPECT_EQ(h.num_edges(), 1);
}

TEST(BlockGraph, OverlapGivesATwoCycle) {
  // GR-5: cliques sharing node b give both Ci -> Cj and Cj -> Ci.
  const DiGraph g = make(3, {{0, 1}, {1, 0}, {1, 2}, {2, 1}});
  const DiGraph h = block_graph(g, maximal_mutual_cliques(g));
  EXPECT_TRUE(h.has_mutual_edge(0, 1));
}

TEST(BlockGraph, BadMemberIsAnInvariantError) {
  EXPECT_THROW(block_graph(DiGraph(2), {{0, 2}}), InvariantError);
}

TEST(Topo, DependenciesComeFirst) {
  // 0 depends on 1, 1 depends on 2: order 2, 1, 0.
  const TopoResult r = dependencies_first_order(make(3, {{0, 1}, {1, 2}}));
  EXPECT_EQ(r.status, TopoStatus::kOk);
  EXPECT_EQ(r.order, (std::vector<int>{2, 1, 0}));
}

TEST(Topo, TieBreakSmallestIndexThenKey) {
  // No edges: index order by default.
  EXPECT_EQ(dependencies_first_order(DiGraph(4)).order, (std::vector<int>{0, 1, 2, 3}));
  // With keys, smallest key first; equal keys fall back to the smaller index.
  const std::vector<int> keys{5, 1, 5, 0};
  EXPECT_EQ(dependencies_first_order(DiGraph(4), keys).order, (std::vector<int>{3, 1, 0, 2}));
  // Keys order the ready set only: 3 (key 0) waits for 2 (key 5).
  const std::vector<int> keys2{2, 1, 5, 0};
  EXPECT_EQ(dependencies_first_order(make(4, {{3, 2}}), keys2).order,
            (std::vector<int>{1, 0, 2, 3}));
}

TEST(Topo, CycleIsAStatusWithTheEmittedPrefix) {
  // 0 -> 1 -> 2 -> 0 is a cycle; 3 is free and emitted first; 4 depends on the cycle.
  const TopoResult r = dependencies_first_order(make(5, {{0, 1}, {1, 2}, {2, 0}, {4, 0}}));
  EXPECT_EQ(r.status, TopoStatus::kCycle);
  EXPECT_EQ(r.order, (std::vector<int>{3}));
}

TEST(Topo, EmptyGraphIsOk) {
  const TopoResult r = dependencies_first_order(DiGraph(0));
  EXPECT_EQ(r.status, TopoStatus::kOk);
  EXPECT_TRUE(r.order.empty());
}

TEST(Topo, WrongNumberOfKeysIsAnInvariantError) {
  const std::vector<int> keys{0};
  EXPECT_THROW(dependencies_first_order(DiGraph(2), keys), InvariantError);
}

TEST(Serialize, KZeroIsEmpty) {
  // GR-4: a K = 0 goal serializes to nothing (the planner reports All Sat).
  const BlockSerialization s = serialize_blocks(DiGraph(0));
  EXPECT_EQ(s.status, SerializeStatus::kEmpty);
  EXPECT_TRUE(s.blocks.empty());
  EXPECT_TRUE(s.cliques.empty());
}

TEST(Serialize, SingleAtom) {
  const BlockSerialization s = serialize_blocks(DiGraph(1));
  EXPECT_EQ(s.status, SerializeStatus::kOk);
  EXPECT_EQ(s.blocks, (Blocks{{0}}));
}

TEST(Serialize, OverlappingCliquesAreACycle) {
  // GR-4: overlapping maximal cliques always fail.
  const BlockSerialization s = serialize_blocks(make(3, {{0, 1}, {1, 0}, {1, 2}, {2, 1}}));
  EXPECT_EQ(s.status, SerializeStatus::kCycle);
  EXPECT_TRUE(s.overlapping_cliques);
  EXPECT_EQ(s.cliques, (Blocks{{0, 1}, {1, 2}}));
  EXPECT_TRUE(s.blocks.empty());
}

TEST(Serialize, OneWayCycleOfBlocks) {
  const BlockSerialization s = serialize_blocks(make(3, {{0, 1}, {1, 2}, {2, 0}}));
  EXPECT_EQ(s.status, SerializeStatus::kCycle);
  EXPECT_FALSE(s.overlapping_cliques);
  EXPECT_EQ(s.cliques, (Blocks{{0}, {1}, {2}}));
}

TEST(Serialize, DoorKeyLockedDoor) {
  // G-15, a locked door: atoms in (entity, predicate) order
  //   0 = !Locked(door_blue), 1 = Open(door_blue), 2 = Holding(key_blue).
  // Open and !Locked depend on each other (one block), and both on Holding(key_blue).
  const DiGraph g = make(3, {{0, 1}, {1, 0}, {0, 2}, {1, 2}});
  const BlockSerialization s = serialize_blocks(g);
  ASSERT_EQ(s.status, SerializeStatus::kOk);
  EXPECT_EQ(s.blocks, (Blocks{{2}, {0, 1}}));
  // With Holding(key_blue) already satisfied (the reference's variant), the focus is the door.
  const std::vector<uint8_t> sat{0, 0, 1};
  EXPECT_EQ(first_unflagged_block(s.blocks, sat), 1);
  const std::vector<uint8_t> none{0, 0, 0};
  EXPECT_EQ(first_unflagged_block(s.blocks, none), 0);
  const std::vector<uint8_t> mixed{1, 0, 1};  // a mixed block is skipped entirely
  EXPECT_EQ(first_unflagged_block(s.blocks, mixed), -1);
}

TEST(Serialize, IndependentBlocksByLowestAtomIndex) {
  // D = 2 DoorKey goal Open(door_red) & Open(door_grey), no dependency: red (atom 0) first.
  EXPECT_EQ(serialize_blocks(DiGraph(2)).blocks, (Blocks{{0}, {1}}));
  // Blocks {0,2} and {1,3} are independent; {4} depends on {1,3}. The block holding the lowest
  // atom goes first.
  const DiGraph g = make(5, {{1, 3}, {3, 1}, {0, 2}, {2, 0}, {4, 1}});
  EXPECT_EQ(serialize_blocks(g).blocks, (Blocks{{0, 2}, {1, 3}, {4}}));
  // Node keys replace indices; a block's key is its smallest member key. {4} has the smallest
  // key but still waits for {1,3}.
  const std::vector<int> keys{10, 11, 12, 13, 0};
  EXPECT_EQ(serialize_blocks(g, keys).blocks, (Blocks{{0, 2}, {1, 3}, {4}}));
  const std::vector<int> keys2{10, 1, 12, 13, 0};
  EXPECT_EQ(serialize_blocks(g, keys2).blocks, (Blocks{{1, 3}, {4}, {0, 2}}));
}

TEST(Serialize, ChainWithABlockOnTop) {
  // 0 -> 1 -> 2 is a chain and the two-atom block {3,4} depends on 0: 2, 1, 0, {3,4}.
  const DiGraph g = make(5, {{0, 1}, {1, 2}, {3, 4}, {4, 3}, {3, 0}});
  EXPECT_EQ(serialize_blocks(g).blocks, (Blocks{{2}, {1}, {0}, {3, 4}}));
}

TEST(FirstUnflagged, ShortFlagsAreAnInvariantError) {
  const std::vector<uint8_t> flags{0};
  EXPECT_THROW((void)first_unflagged_block({{0, 1}}, flags), InvariantError);
  EXPECT_EQ(first_unflagged_block({}, flags), -1);
}

// The reference's networkx 2.8 order: Kahn by generations over "dependents first", then
// reversed. Worked by hand from networkx's topological_generations.
TEST(NetworkxOrder, EdgelessGraphGoesHighestFirst) {
  const auto r = networkx_dependencies_first_order(DiGraph(4));
  ASSERT_EQ(r.status, TopoStatus::kOk);
  EXPECT_EQ(r.order, (std::vector<int>{3, 2, 1, 0}));
  // Ours puts the lowest first.
  EXPECT_EQ(dependencies_first_order(DiGraph(4)).order, (std::vector<int>{0, 1, 2, 3}));
}

TEST(NetworkxOrder, GenerationsThenReversed) {
  // 0 depends on 1; 2 independent. Generations: {0, 2}, {1}; sort [0, 2, 1]; reversed [1, 2, 0].
  DiGraph g(3);
  g.add_edge(0, 1);
  auto r = networkx_dependencies_first_order(g);
  ASSERT_EQ(r.status, TopoStatus::kOk);
  EXPECT_EQ(r.order, (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(dependencies_first_order(g).order, (std::vector<int>{1, 0, 2}));
  // A chain 3 -> 2 -> 1 -> 0 with 4 free: [3, 4], [2], [1], [0] -> reversed 0 1 2 4 3.
  DiGraph c(5);
  c.add_edge(3, 2);
  c.add_edge(2, 1);
  c.add_edge(1, 0);
  EXPECT_EQ(networkx_dependencies_first_order(c).order, (std::vector<int>{0, 1, 2, 4, 3}));
}

TEST(NetworkxOrder, CycleIsReported) {
  DiGraph g(3);
  g.add_edge(0, 1);
  g.add_edge(1, 0);
  const auto r = networkx_dependencies_first_order(g);
  EXPECT_EQ(r.status, TopoStatus::kCycle);
  EXPECT_TRUE(r.order.empty());
}

}  // namespace
}  // namespace rpn::graph
