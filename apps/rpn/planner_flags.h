#pragma once
// The planner flags of `rpn eval`, `rpn plan` and `rpn bench eval` (--planner, --model,
// --serialization, --tie-break, --max-depth, --plain-torch), read into an eval::PlannerChoice;
// eval::select_planner (rpn/eval/select) turns that into the planner factory.

#include "flags.h"

#include "rpn/base/result.h"
#include "rpn/envs/env.h"
#include "rpn/eval/select/planner_select.h"

namespace rpn::cli {

void add_planner_flags(FlagParser& parser);

// The choice the flags make, then its planner; `probe` (an env of the task) is reset to instance 0
// first, a valid state for the checkpoint's observation-shape check. Errors: a malformed
// --max-depth, then select_planner's.
Result<eval::PlannerSelection> select_planner(const Flags& flags, envs::Env& probe);

}  // namespace rpn::cli
