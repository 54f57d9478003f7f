# The planner a PlannerChoice selects (docs/decisions.md PY-5): the ground-truth oracle, or the
# planner of a checkpoint through planning/learned. Builds without libtorch compile the other
# model loader, which refuses --model with one line, so no source needs an #ifdef.
if(RPN_WITH_TORCH)
  rpn_add_library(rpn_eval_select
    SOURCES planner_select.cc model_planner_torch.cc
    DEPS rpn_eval rpn_planning rpn_planning_learned nlohmann_json::nlohmann_json)
else()
  rpn_add_library(rpn_eval_select
    SOURCES planner_select.cc model_planner_none.cc
    DEPS rpn_eval rpn_planning nlohmann_json::nlohmann_json)
endif()
