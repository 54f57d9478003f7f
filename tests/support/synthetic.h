#pragma once
// Hand-built demonstration records for the model and trainer tests: small episodes whose labels
// follow the layout of records.h (levels, focus, satisfied and dependency rows), with a learnable
// structure (the state bits determine the labels) so that short training runs can be checked.

#include <cstdint>
#include <memory>
#include <vector>

#include "rpn/data/records.h"

namespace rpn::testing {

struct SyntheticSpec {
  int num_objects = 4;  // N
  int features = 6;     // D (raw rows) -- ignored for images
  bool images = false;  // (N x 24 x 24 x 3) crops instead of rows
  bool pairs = false;   // E = N + N^2 instead of N
  int predicates = 5;   // P
  int episodes = 8;
  int steps = 6;  // per episode, including the final done step
  uint64_t seed = 1;
};

inline int synthetic_entities(const SyntheticSpec& s) {
  return s.pairs ? s.num_objects + s.num_objects * s.num_objects : s.num_objects;
}

// Every step: L in 1..3 levels; level l's goal is one atom on entity (k + l) % E with predicate
// (k + l) % P where k = the object whose row starts with 1 (state bit 0); the focus is that atom;
// reachable only at the leaf; satisfied rows one per level (label = state bit 1 of the object);
// dependency rows: none when L == 1, else one pair of the level-0 atom with itself shifted.
std::vector<data::Episode> synthetic_episodes(const SyntheticSpec& s);

// synthetic_episodes(s), shared.
std::shared_ptr<const std::vector<data::Episode>> shared_episodes(const SyntheticSpec& s);

}  // namespace rpn::testing
