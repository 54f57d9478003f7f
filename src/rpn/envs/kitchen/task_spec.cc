#include "rpn/envs/kitchen/task_spec.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

namespace rpn::envs::kitchen {

namespace {

// The reference's ingredient order (problems_pb.py:82-84).
constexpr ObjectId kIngredients[6] = {kCabbage, kTomato, kPumpkin, kPear, kOrange, kBanana};

// Recursive subset-sum over `numbers` (the list [0..M] repeated I times), yielding in-order
// subsequences that reach `target`, as the reference's generator does. Subsequences longer than
// `max_len` cannot produce a result of length max_len, so they are pruned (same output, same
// order).
void subset_sum(const std::vector<int>& numbers, size_t from, int target, size_t max_len,
                std::vector<int>& partial, int sum, std::vector<std::vector<int>>& out) {
  if (sum == target) {
    out.push_back(partial);
    return;
  }
  if (sum > target || partial.size() >= max_len) return;
  for (size_t i = from; i < numbers.size(); ++i) {
    partial.push_back(numbers[i]);
    subset_sum(numbers, i + 1, target, max_len, partial, sum + numbers[i], out);
    partial.pop_back();
  }
}

bool parse_int_after(std::string_view part, char prefix, int& out) {
  if (part.size() < 2 || part[0] != prefix) return false;
  const char* b = part.data() + 1;
  const char* e = part.data() + part.size();
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e;
}

symbolic::Atom unary(ObjectId o, int predicate) {
  return {kitchen_domain()->unary_entity(o.index), predicate, true};
}
symbolic::Atom on(ObjectId a, ObjectId b) {
  return {kitchen_domain()->pair_entity(a.index, b.index), kOn, true};
}

}  // namespace

std::string KitchenTaskSpec::name() const {
  if (max_per_dish == ingredients) return fmt::format("kitchen-i{}-d{}", ingredients, dishes);
  return fmt::format("kitchen-i{}-d{}-m{}", ingredients, dishes, max_per_dish);
}

Status KitchenTaskSpec::validate() const {
  if (ingredients < 1 || ingredients > 6) {
    return Error{fmt::format("kitchen task: ingredients I={} must be in 1..6", ingredients)};
  }
  if (dishes < 1 || dishes > 3) {
    return Error{fmt::format("kitchen task: dishes D={} must be in 1..3", dishes)};
  }
  if (max_per_dish < 1 || max_per_dish > 6) {
    return Error{fmt::format("kitchen task: max per dish M={} must be in 1..6", max_per_dish)};
  }
  if (max_per_dish * dishes < ingredients) {
    return Error{fmt::format("kitchen task: M*D = {} < I = {}: the ingredients do not fit",
                             max_per_dish * dishes, ingredients)};
  }
  return ok_status();
}

Result<KitchenTaskSpec> parse_task_name(std::string_view name) {
  // kitchen-iI-dD[-mM]
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t dash = name.find('-', start);
    parts.push_back(name.substr(start, dash == std::string_view::npos ? dash : dash - start));
    if (dash == std::string_view::npos) break;
    start = dash + 1;
  }
  KitchenTaskSpec spec;
  const auto bad = [&] {
    return Error{
        fmt::format("kitchen task '{}': expected kitchen-iI-dD or kitchen-iI-dD-mM", name)};
  };
  if ((parts.size() != 3 && parts.size() != 4) || parts[0] != "kitchen") return bad();
  if (!parse_int_after(parts[1], 'i', spec.ingredients)) return bad();
  if (!parse_int_after(parts[2], 'd', spec.dishes)) return bad();
  spec.max_per_dish = spec.ingredients;
  if (parts.size() == 4 && !parse_int_after(parts[3], 'm', spec.max_per_dish)) return bad();
  RPN_RETURN_IF_ERROR(spec.validate());
  return spec;
}

std::vector<std::array<int, 3>> enumerate_splits(const KitchenTaskSpec& spec) {
  std::vector<int> numbers;
  for (int k = 0; k < spec.ingredients; ++k) {
    for (int v = 0; v <= spec.max_per_dish; ++v) numbers.push_back(v);
  }
  std::vector<std::vector<int>> sums;
  std::vector<int> partial;
  subset_sum(numbers, 0, spec.ingredients, static_cast<size_t>(spec.dishes), partial, 0, sums);
  int dishes = spec.dishes;
  if (std::none_of(sums.begin(), sums.end(),
                   [&](const auto& s) { return s.size() == static_cast<size_t>(dishes); })) {
    // More slots than the list can fill (I = 1, D = 3): the splits of D = I, the same set of
    // slot assignments (docs/decisions.md K-2).
    dishes = std::min(spec.dishes, spec.ingredients);
    sums.clear();
    subset_sum(numbers, 0, spec.ingredients, static_cast<size_t>(dishes), partial, 0, sums);
  }
  std::vector<std::array<int, 3>> splits;
  for (const auto& s : sums) {
    if (s.size() != static_cast<size_t>(dishes)) continue;
    std::array<int, 3> padded{0, 0, 0};
    std::copy(s.begin(), s.end(), padded.begin());
    // itertools.permutations order: permutations of positions in lexicographic order.
    std::array<int, 3> idx{0, 1, 2};
    do {
      const std::array<int, 3> p{padded[static_cast<size_t>(idx[0])],
                                 padded[static_cast<size_t>(idx[1])],
                                 padded[static_cast<size_t>(idx[2])]};
      if (std::find(splits.begin(), splits.end(), p) == splits.end()) splits.push_back(p);
    } while (std::next_permutation(idx.begin(), idx.end()));
  }
  return splits;
}

std::vector<Meal> enumerate_meals(const KitchenTaskSpec& spec) {
  const auto splits = enumerate_splits(spec);
  std::vector<Meal> meals;
  // Ordered I-permutations of the 6 ingredients in itertools order: lexicographic in the
  // position indices.
  const int n = 6, k = spec.ingredients;
  std::vector<int> pick(static_cast<size_t>(k));
  std::vector<bool> used(static_cast<size_t>(n), false);
  auto rec = [&](auto&& self, int depth) -> void {
    if (depth == k) {
      for (const auto& split : splits) {
        Meal meal;
        int pos = 0;
        for (size_t d = 0; d < 3; ++d) {
          for (int c = 0; c < split[d]; ++c) {
            meal.dishes[d].push_back(kIngredients[pick[static_cast<size_t>(pos++)]]);
          }
        }
        meals.push_back(std::move(meal));
      }
      return;
    }
    for (int i = 0; i < n; ++i) {
      if (used[static_cast<size_t>(i)]) continue;
      used[static_cast<size_t>(i)] = true;
      pick[static_cast<size_t>(depth)] = i;
      self(self, depth + 1);
      used[static_cast<size_t>(i)] = false;
    }
  };
  rec(rec, 0);
  return meals;
}

Problem make_problem(const Meal& meal, const std::array<int, 3>& plates) {
  constexpr ObjectId kServings[3] = {kServing1, kServing2, kServing3};
  Problem p;
  bool first = true;
  std::vector<ObjectId> cookwares;
  for (size_t d = 0; d < 3; ++d) {
    if (meal.dishes[d].empty()) continue;
    const ObjectId plate{kPlate0.index + plates[d]};
    const ObjectId serving = kServings[d];
    // Goal: on(plate, serving), then per ingredient on(ing, plate), cooked(ing).
    p.goal.push_back(on(plate, serving));
    for (const auto ing : meal.dishes[d]) {
      p.goal.push_back(on(ing, plate));
      p.goal.push_back(unary(ing, kCooked));
    }
    for (size_t i = 0; i < meal.dishes[d].size(); ++i) {
      const ObjectId ing = meal.dishes[d][i];
      const ObjectId cw = object_info(ing).category == Category::kFruit ? kPan : kPot;
      const auto cleaned = unary(ing, kCleaned), cooked = unary(ing, kCooked);
      const auto on_sink = on(ing, kSink), on_cw = on(ing, cw);
      if (first) {
        const auto sink_on = unary(kSink, kActivated), stove_on = unary(kStove, kActivated);
        p.steps.push_back({on_sink});
        p.steps.push_back({cleaned, sink_on});
        p.steps.push_back({on(cw, kStove)});
        p.steps.push_back({on_cw});
        p.steps.push_back({cleaned, cooked, stove_on});
        p.dependencies.push_back({cleaned, sink_on});
        p.dependencies.push_back({sink_on, cleaned});
        p.dependencies.push_back({cooked, stove_on});
        p.dependencies.push_back({stove_on, cooked});
        first = false;
      } else {
        p.steps.push_back({cleaned, on_sink});
        if (std::find(cookwares.begin(), cookwares.end(), cw) == cookwares.end()) {
          p.steps.push_back({on(cw, kStove)});
        }
        p.steps.push_back({cleaned, cooked, on_cw});
        p.dependencies.push_back({cleaned, on_sink});
        p.dependencies.push_back({on_sink, cleaned});
        p.dependencies.push_back({cooked, on_cw});
        p.dependencies.push_back({on_cw, cooked});
      }
      if (std::find(cookwares.begin(), cookwares.end(), cw) == cookwares.end()) {
        cookwares.push_back(cw);
      }
      if (i == 0) p.steps.push_back({on(plate, serving)});
      p.steps.push_back({on(ing, plate)});
      p.dependencies.push_back({cooked, cleaned});
      p.dependencies.push_back({on(ing, plate), cooked});
      p.dependencies.push_back({on(ing, plate), on(plate, serving)});
    }
  }
  p.steps.push_back(p.goal);
  return p;
}

}  // namespace rpn::envs::kitchen
