// graph/astar.h: optimality against BFS on random 4-connected mazes, the FIFO tie-break, the
// no-path and expansion-limit statuses, and reuse of one AStar across searches.

#include "rpn/graph/astar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <queue>
#include <vector>

#include "rpn/base/rng.h"

namespace rpn::graph {
namespace {

struct Maze {
  int w = 0, h = 0;
  std::vector<uint8_t> blocked;  // (h x w)
  bool free(int x, int y) const {
    return x >= 0 && y >= 0 && x < w && y < h && !blocked[static_cast<size_t>(y * w + x)];
  }
};

Maze random_maze(Rng& rng, int w, int h, double density) {
  Maze m{w, h, std::vector<uint8_t>(static_cast<size_t>(w * h))};
  for (auto& b : m.blocked) b = rng.bernoulli(density) ? 1 : 0;
  return m;
}

std::vector<int> bfs(const Maze& m, int start) {
  std::vector<int> dist(static_cast<size_t>(m.w * m.h), -1);
  std::queue<int> q;
  dist[static_cast<size_t>(start)] = 0;
  q.push(start);
  static constexpr int kD[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  while (!q.empty()) {
    const int s = q.front();
    q.pop();
    for (const auto& d : kD) {
      const int x = s % m.w + d[0], y = s / m.w + d[1];
      if (!m.free(x, y) || dist[static_cast<size_t>(y * m.w + x)] >= 0) continue;
      dist[static_cast<size_t>(y * m.w + x)] = dist[static_cast<size_t>(s)] + 1;
      q.push(y * m.w + x);
    }
  }
  return dist;
}

auto maze_successors(const Maze& m) {
  return [&m](int s, auto&& emit) {
    static constexpr int kD[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (const auto& d : kD) {
      const int x = s % m.w + d[0], y = s / m.w + d[1];
      if (m.free(x, y)) emit(y * m.w + x, 1.0);
    }
  };
}

TEST(AStar, MatchesBfsOnRandomMazes) {
  Rng rng(7);
  AStar astar;
  std::vector<int> path;
  int found = 0, unreachable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 5 + static_cast<int>(rng.below(20)), h = 5 + static_cast<int>(rng.below(20));
    Maze m = random_maze(rng, w, h, 0.3);
    const int start = static_cast<int>(rng.below(static_cast<uint64_t>(w * h)));
    const int goal = static_cast<int>(rng.below(static_cast<uint64_t>(w * h)));
    m.blocked[static_cast<size_t>(start)] = 0;
    m.blocked[static_cast<size_t>(goal)] = 0;
    astar.resize(w * h);
    const auto dist = bfs(m, start);
    const int gx = goal % w, gy = goal / w;
    const auto heur = [&](int s) {  // Manhattan: consistent on 4-connected unit grids
      return static_cast<double>(std::abs(s % w - gx) + std::abs(s / w - gy));
    };
    const AStarStatus st = astar.search(start, goal, maze_successors(m), heur, &path);
    if (dist[static_cast<size_t>(goal)] < 0) {
      EXPECT_EQ(st, AStarStatus::kNoPath);
      EXPECT_TRUE(path.empty());
      ++unreachable;
      continue;
    }
    ASSERT_EQ(st, AStarStatus::kFound);
    ++found;
    ASSERT_EQ(static_cast<int>(path.size()) - 1, dist[static_cast<size_t>(goal)]);
    EXPECT_EQ(path.front(), start);
    EXPECT_EQ(path.back(), goal);
    EXPECT_DOUBLE_EQ(astar.cost_to(goal), dist[static_cast<size_t>(goal)]);
    for (size_t i = 1; i < path.size(); ++i) {  // consecutive states are neighbours
      const int a = path[i - 1], b = path[i];
      EXPECT_EQ(std::abs(a % w - b % w) + std::abs(a / w - b / w), 1);
      EXPECT_TRUE(m.free(b % w, b / w));
    }
  }
  EXPECT_GT(found, 100);
  EXPECT_GT(unreachable, 5);
}

// The zero heuristic: A* as Dijkstra.
double zero(int) { return 0.0; }

// The path of a search from `start` to `goal` with the zero heuristic, expected to be found.
template <typename Successors>
std::vector<int> found_path(AStar& astar, int start, int goal, const Successors& succ) {
  std::vector<int> path;
  EXPECT_EQ(astar.search(start, goal, succ, zero, &path), AStarStatus::kFound);
  return path;
}

TEST(AStar, TieBreakIsFirstInsertedAmongEqualF) {
  // Open 3 x 3 grid, zero heuristic: from the centre-left (0,1) to (2,1). Successor order east,
  // south, west, north. Two shortest paths of cost 2 exist only via (1,1); use a diamond instead:
  // states 0 -> {1, 2} -> 3, both cost 2. The successor listed first must win.
  const auto diamond = [](int first, int second) {
    return [=](int s, auto&& emit) {
      if (s == 0) {
        emit(first, 1.0);
        emit(second, 1.0);
      } else if (s == 1 || s == 2) {
        emit(3, 1.0);
      }
    };
  };
  AStar astar(4);
  EXPECT_EQ(found_path(astar, 0, 3, diamond(1, 2)), (std::vector<int>{0, 1, 3}));
  // Listing 2 first flips the choice.
  EXPECT_EQ(found_path(astar, 0, 3, diamond(2, 1)), (std::vector<int>{0, 2, 3}));
}

TEST(AStar, CheaperLaterPathReplacesParent) {
  // 0 -> 1 (cost 5), 0 -> 2 (1), 2 -> 1 (1), 1 -> 3 (1): the best path is 0 2 1 3 (cost 3).
  const auto succ = [](int s, auto&& emit) {
    if (s == 0) {
      emit(1, 5.0);
      emit(2, 1.0);
    } else if (s == 2) {
      emit(1, 1.0);
    } else if (s == 1) {
      emit(3, 1.0);
    }
  };
  AStar astar(4);
  EXPECT_EQ(found_path(astar, 0, 3, succ), (std::vector<int>{0, 2, 1, 3}));
  EXPECT_DOUBLE_EQ(astar.cost_to(3), 3.0);
}

TEST(AStar, StartIsGoalAndLimit) {
  const auto chain = [](int s, auto&& emit) {
    if (s < 99) emit(s + 1, 1.0);
  };
  AStar astar(100);
  EXPECT_EQ(found_path(astar, 5, 5, chain), (std::vector<int>{5}));
  std::vector<int> path;
  AStarStats stats;
  EXPECT_EQ(astar.search(0, 99, chain, zero, &path, 10, &stats), AStarStatus::kLimit);
  EXPECT_EQ(stats.expansions, 10);
  EXPECT_TRUE(path.empty());
  EXPECT_EQ(found_path(astar, 0, 99, chain).size(), 100u);
}

}  // namespace
}  // namespace rpn::graph
