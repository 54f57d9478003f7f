#pragma once
// Internal to rpn_eval_select: the planner of a checkpoint. Two definitions, one per build
// (model_planner_torch.cc with libtorch, model_planner_none.cc without), chosen in CMake.

#include <filesystem>

#include "rpn/eval/select/planner_select.h"
#include "rpn/planning/planner.h"

namespace rpn::eval::detail {

Result<PlannerSelection> select_model_planner(const std::filesystem::path& path,
                                              const envs::Env& probe, bool plain_torch,
                                              bool nonempty_focus,
                                              const planning::PlanOptions& options);

}  // namespace rpn::eval::detail
