#include "rpn/envs/grid/grid_tasks.h"

#include <fmt/format.h>

#include <string>
#include <vector>

namespace rpn::envs::grid {

namespace {

std::vector<GridEnvOptions> all_task_options() {
  std::vector<GridEnvOptions> out;
  for (int d = 1; d <= 6; ++d) {
    GridEnvOptions o;
    o.info = {
        fmt::format("doorkey-d{}", d), "doorkey",
        fmt::format("open {} of 6 doors (locked ones need their key){}", d,
                    d == 2 ? "; paper training task" : (d == 4 || d == 6 ? "; paper eval" : "")),
        100};
    o.task.layout = Layout::kDoorKey;
    o.task.num_doors = d;
    out.push_back(o);
  }
  struct Rg {
    const char* name;
    RoomGoalVariant v;
    const char* what;
  };
  const Rg rgs[] = {
      {"roomgoal-kd", RoomGoalVariant::kKeyDoor, "k-d: fetch the key, open the locked target door"},
      {"roomgoal-dg", RoomGoalVariant::kDoorGoal, "d-g: open the target door, stand on its tile"},
      {"roomgoal-kdg", RoomGoalVariant::kKeyDoorGoal, "k-d-g: key, locked door, tile; paper eval"},
      {"roomgoal-train", RoomGoalVariant::kTrainMix,
       "k-d or d-g by a fair coin per seed; training"},
  };
  for (const auto& r : rgs) {
    GridEnvOptions o;
    o.info = {r.name, "roomgoal", r.what, 100};
    o.task.layout = Layout::kRoomGoal;
    o.task.variant = r.v;
    out.push_back(o);
  }
  return out;
}

}  // namespace

Result<GridEnvOptions> grid_task_options(std::string_view name) {
  std::string names;
  for (const auto& o : all_task_options()) {
    if (o.info.name == name) return o;
    names += (names.empty() ? "" : ", ") + o.info.name;
  }
  return Error{fmt::format("unknown grid task '{}' (valid: {})", name, names)};
}

Result<std::unique_ptr<GridEnv>> make_grid_env(std::string_view name) {
  auto o = grid_task_options(name);
  if (!o.ok()) return o.error();
  return GridEnv::create(*o);
}

void register_grid_tasks(TaskRegistry& registry) {
  registry.add_domain(doorkey_domain());
  registry.add_domain(roomgoal_domain());
  for (const auto& o : all_task_options()) {
    registry.add(o.info, [o]() -> Result<std::unique_ptr<Env>> {
      auto env = GridEnv::create(o);
      if (!env.ok()) return env.error();
      return std::unique_ptr<Env>(std::move(*env));
    });
  }
}

}  // namespace rpn::envs::grid
