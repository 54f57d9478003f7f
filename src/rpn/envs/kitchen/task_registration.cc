#include "rpn/envs/kitchen/task_registration.h"

#include <fmt/format.h>

#include "rpn/envs/kitchen/kitchen_env.h"

namespace rpn::envs::kitchen {

namespace {

void add_task(TaskRegistry& registry, const KitchenTaskSpec& spec) {
  KitchenEnvOptions options;
  options.task = spec;
  TaskInfo info;
  info.name = spec.name();
  info.domain = "kitchen";
  const size_t meals = enumerate_meals(spec).size();
  info.description =
      spec.max_per_dish == spec.ingredients
          ? fmt::format("Kitchen 3D: {} ingredient(s), {} dish slot(s), {} meals", spec.ingredients,
                        spec.dishes, meals)
          : fmt::format(
                "Kitchen 3D: {} ingredient(s), {} dish slot(s), at most {} per dish, {} "
                "meals",
                spec.ingredients, spec.dishes, spec.max_per_dish, meals);
  info.max_planner_calls = 10 * spec.ingredients;
  info.generator_version = kKitchenGeneratorVersion;
  registry.add(info, [options]() -> Result<std::unique_ptr<Env>> {
    auto env = KitchenEnv::create(options);
    if (!env.ok()) return env.error();
    return std::unique_ptr<Env>(std::move(*env));
  });
}

}  // namespace

void register_kitchen_tasks(TaskRegistry& registry) {
  registry.add_domain(kitchen_domain());
  // kitchen-iI-dD (M = I), then the 21 kitchen-iI-dD-mM with M < I that fit (M * D >= I); M >= I
  // is the same task as M = I and has only the short name (K-2).
  for (int i = 1; i <= 6; ++i) {
    for (int d = 1; d <= 3; ++d) {
      add_task(registry, KitchenTaskSpec{.ingredients = i, .dishes = d, .max_per_dish = i});
    }
  }
  for (int i = 1; i <= 6; ++i) {
    for (int d = 1; d <= 3; ++d) {
      for (int m = 1; m < i; ++m) {
        const KitchenTaskSpec spec{.ingredients = i, .dishes = d, .max_per_dish = m};
        if (spec.validate().ok()) add_task(registry, spec);
      }
    }
  }
}

}  // namespace rpn::envs::kitchen
