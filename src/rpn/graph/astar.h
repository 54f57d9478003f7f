#pragma once
// Generic A* on an implicit graph whose states are dense integer ids 0..num_states-1.
// Hand-written rather than a library's (Boost Graph's astar_search) on purpose: the tie-break
// below is part of the expert's and controllers' determinism (G-4), and the search keeps its
// storage across calls, which the controllers' many small searches need for speed.
//
// Input representation: the caller supplies
//   successors(s, emit)  calls emit(t, cost) for each successor t of s (cost >= 0), in a fixed
//                        order; the order is part of the tie-break below;
//   heuristic(s)         a consistent (hence admissible) lower bound on the cost from s to the
//   goal.
// Output: a cheapest path start -> goal (both included), or a status saying why there is none.
//
// Tie-break (deterministic, documented in docs/decisions.md G-4): the open list pops the entry
// with the smallest f = g + h; among equal f the entry inserted first (a FIFO insertion counter),
// which is the reference's "first node in insertion order with strictly minimal f" rule. A state
// is re-inserted only when its g strictly improves, and an entry popped for an already-closed
// state is skipped (lazy deletion); with a consistent heuristic this gives the same optimal cost
// as the reference's duplicate re-expansion.
// The goal test is applied when a state is popped.
//
// Complexity: O(X log X) for X expansions, X <= min(num_states, max_expansions). All storage is
// owned by the AStar object and reused across searches (no allocation after the first few
// searches; per-search reset is O(1) through generation stamps).

#include <algorithm>
#include <cstdint>
#include <vector>

namespace rpn::graph {

enum class AStarStatus : uint8_t {
  kFound,   // path holds a cheapest start -> goal path
  kNoPath,  // the open list emptied: goal unreachable
  kLimit,   // max_expansions reached before the goal was popped
};

struct AStarStats {
  int expansions = 0;  // states popped and expanded
  int pushes = 0;      // open-list insertions
};

class AStar {
 public:
  explicit AStar(int num_states = 0) { resize(num_states); }

  void resize(int num_states) {
    num_states_ = num_states;
    g_.assign(static_cast<size_t>(num_states), 0.0);
    parent_.assign(static_cast<size_t>(num_states), -1);
    seen_.assign(static_cast<size_t>(num_states), 0);
    closed_.assign(static_cast<size_t>(num_states), 0);
    generation_ = 0;
  }
  int num_states() const { return num_states_; }

  // Searches start -> goal. On kFound, *path (cleared first) holds the states from start to goal
  // inclusive. Precondition: 0 <= start, goal < num_states().
  template <typename Successors, typename Heuristic>
  AStarStatus search(int start, int goal, Successors&& successors, Heuristic&& heuristic,
                     std::vector<int>* path, int max_expansions = 10000,
                     AStarStats* stats = nullptr) {
    next_generation();
    path->clear();
    heap_.clear();
    uint32_t seq = 0;
    AStarStats local;
    touch(start, 0.0, -1);
    push({heuristic(start), seq++, start});
    ++local.pushes;
    AStarStatus status = AStarStatus::kNoPath;
    while (!heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end(), Later{});
      const Entry e = heap_.back();
      heap_.pop_back();
      if (closed_[static_cast<size_t>(e.state)] == generation_) continue;  // stale duplicate
      if (e.state == goal) {
        status = AStarStatus::kFound;
        break;
      }
      if (local.expansions >= max_expansions) {
        status = AStarStatus::kLimit;
        break;
      }
      closed_[static_cast<size_t>(e.state)] = generation_;
      ++local.expansions;
      const double g_here = g_[static_cast<size_t>(e.state)];
      successors(e.state, [&](int t, double cost) {
        const size_t ti = static_cast<size_t>(t);
        if (closed_[ti] == generation_) return;
        const double g_new = g_here + cost;
        if (seen_[ti] == generation_ && !(g_new < g_[ti])) return;
        touch(t, g_new, e.state);
        push({g_new + heuristic(t), seq++, t});
        ++local.pushes;
      });
    }
    if (status == AStarStatus::kFound) {
      for (int s = goal; s != -1; s = parent_[static_cast<size_t>(s)]) path->push_back(s);
      std::reverse(path->begin(), path->end());
    }
    if (stats != nullptr) *stats = local;
    return status;
  }

  // Cost of the last found path's goal (valid after kFound).
  double cost_to(int state) const { return g_[static_cast<size_t>(state)]; }

 private:
  struct Entry {
    double f;
    uint32_t seq;
    int state;
  };
  // std heap is a max-heap: "later" entries sink.
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      return a.f > b.f || (a.f == b.f && a.seq > b.seq);
    }
  };

  void next_generation() {
    if (++generation_ == 0) {  // wrapped: clear the stamps once every 2^32 searches
      std::fill(seen_.begin(), seen_.end(), 0);
      std::fill(closed_.begin(), closed_.end(), 0);
      generation_ = 1;
    }
  }
  void touch(int s, double g, int parent) {
    const size_t i = static_cast<size_t>(s);
    seen_[i] = generation_;
    g_[i] = g;
    parent_[i] = parent;
  }
  void push(const Entry& e) {
    heap_.push_back(e);
    std::push_heap(heap_.begin(), heap_.end(), Later{});
  }

  int num_states_ = 0;
  uint32_t generation_ = 0;
  std::vector<double> g_;         // (num_states) best known cost from start
  std::vector<int> parent_;       // (num_states) predecessor on that path, -1 at start
  std::vector<uint32_t> seen_;    // (num_states) generation in which g_/parent_ were set
  std::vector<uint32_t> closed_;  // (num_states) generation in which the state was expanded
  std::vector<Entry> heap_;       // open list
};

}  // namespace rpn::graph
