#pragma once
// The grid tasks by name (docs/decisions.md G-15): doorkey-d1 .. doorkey-d6, roomgoal-kd,
// roomgoal-dg, roomgoal-kdg, roomgoal-train (k-d or d-g by a fair coin from each seed), and the
// doorkey / roomgoal domains.

#include <memory>
#include <string_view>

#include "rpn/base/result.h"
#include "rpn/envs/grid/grid_env.h"
#include "rpn/envs/task_registry.h"

namespace rpn::envs::grid {

// Adds every grid task (max_planner_calls = 100, E-7) and both domains.
void register_grid_tasks(TaskRegistry& registry);

// The options of a grid task by name; error for an unknown name.
Result<GridEnvOptions> grid_task_options(std::string_view name);

// A GridEnv for a task name (typed access for tests and tools).
Result<std::unique_ptr<GridEnv>> make_grid_env(std::string_view name);

}  // namespace rpn::envs::grid
