#pragma once
// Kitchen task names and meal enumeration (docs/decisions.md K-2, K-22): `kitchen-iI-dD[-mM]` with
// I ingredients, D dish slots and at most M ingredients per dish (M = I by default). A meal
// assigns an ordered I-permutation of the six ingredients, sliced by a split, to serving1..3.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/envs/kitchen/objects.h"

namespace rpn::envs::kitchen {

struct KitchenTaskSpec {
  int ingredients = 3;       // I in 1..6
  int dishes = 2;            // D in 1..3 (slots; empty slots allowed, K-2)
  int max_per_dish = 3;      // M in 1..6, M * D >= I
  std::string name() const;  // canonical: "kitchen-i3-d2" (the "-mM" suffix only when M != I)
  Status validate() const;
};

// Parses "kitchen-i3-d2" or "kitchen-i4-d3-m2". Errors name the problem.
Result<KitchenTaskSpec> parse_task_name(std::string_view name);

// One meal: the ingredients of dish k (served on serving{k+1}), each in meal order.
struct Meal {
  std::array<std::vector<ObjectId>, 3> dishes;
};

// The dish-size splits of K-22, in the reference's first-seen order.
std::vector<std::array<int, 3>> enumerate_splits(const KitchenTaskSpec& spec);
// All meals of a task: ingredient permutations (itertools order) x splits.
std::vector<Meal> enumerate_meals(const KitchenTaskSpec& spec);

// The problem of a meal with plate order `plates` (dish k uses plate_{plates[k]}): the goal, the
// expert's intermediate steps and the dependencies of K-22.
Problem make_problem(const Meal& meal, const std::array<int, 3>& plates);

}  // namespace rpn::envs::kitchen
