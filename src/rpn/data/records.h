#pragma once
// In-memory demonstration records: what the expert recorder produces, what dataset files store
// (docs/data-format.md) and what the trainer's batcher reads. Owned by the data module; others
// read these structs, extend them only in agreement with it.
//
// Notation: N objects, E entities, P predicates, L levels of the step's extended trace.

#include <cstdint>
#include <string>
#include <vector>

#include "rpn/envs/env.h"
#include "rpn/symbolic/goal.h"

namespace rpn::data {

// The labels of one recorded step (docs/decisions.md D-16).
struct StepLabels {
  int num_levels = 0;               // L >= 1; level 0 = final-goal level, L-1 = leaf
  std::vector<uint8_t> goal;        // (L x E x P) 0/1 values of all atoms of the level
  std::vector<uint8_t> goal_mask;   // (L x E x P) 1 where the level has an atom
  std::vector<uint8_t> focus;       // (L x E x P) 1 at the atoms of the level's focus group
  std::vector<uint8_t> reachable;   // (L) 1 only at the leaf level
  // One row per atom per level: [level, entity, value (P), mask (P), label]  -> (S x (3 + 2P)).
  std::vector<int32_t> satisfied;
  // One row per ordered pair of distinct atoms of a level:
  // [level, e1, e2, value1 (P), mask1 (P), value2 (P), mask2 (P), label]    -> (Q x (4 + 4P)).
  // Q = 0 when no level has two atoms (the reference's dummy row is not stored, D-3).
  std::vector<int32_t> dependency;
};

// One recorded step: the state before a primitive action, the action, and the labels.
struct Step {
  int action = 0;                  // index into the env's action_names()
  std::vector<uint8_t> observation;  // prod(Episode::observation_shape) values
  std::vector<uint8_t> symbolic;     // (E x P) symbolic state
  std::vector<envs::NamedArray> extras;  // domain extras ("grid_state", "boxes", ...)
  StepLabels labels;
};

// One demonstration. The last step is the end-of-sequence ("done") record, never trained on.
struct Episode {
  std::string task;                        // "doorkey-d2"
  uint64_t seed = 0;                       // the instance seed reset() was called with
  int index = 0;                           // demonstration index within its dataset
  int rejected = 0;                        // unsolvable instances drawn before this one (D-4)
  std::vector<symbolic::Atom> goal;        // final goal
  std::vector<int64_t> observation_shape;  // e.g. (N x F) or (N x 24 x 24 x 3)
  std::vector<Step> steps;
};

}  // namespace rpn::data
