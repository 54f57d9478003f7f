#pragma once
// Registers the kitchen tasks kitchen-iI-dD (I in 1..6, D in 1..3, K-2) and the kitchen domain.

#include "rpn/envs/task_registry.h"

namespace rpn::envs::kitchen {

void register_kitchen_tasks(TaskRegistry& registry);

}  // namespace rpn::envs::kitchen
