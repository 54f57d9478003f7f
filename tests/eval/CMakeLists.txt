rpn_add_test(eval_tests SOURCES eval_test.cc DEPS rpn_eval rpn_envs_grid rpn_test_support)
# End-to-end runs of build/rpn eval / plan / bench eval (each rpn start costs ~2 s with libtorch,
# so the error cases are a binary of their own).
rpn_add_test(eval_cli_tests SOURCES eval_cli_test.cc
  DEPS rpn_viz rpn_test_support nlohmann_json::nlohmann_json fmt::fmt LABELS slow)
add_dependencies(eval_cli_tests rpn)
rpn_add_test(eval_cli_errors_tests SOURCES eval_cli_errors_test.cc DEPS rpn_base rpn_test_support
  LABELS slow)
add_dependencies(eval_cli_errors_tests rpn)
# eval::select_planner and eval::draw_trial; with torch, select_planner on a real checkpoint.
rpn_add_test(eval_select_tests SOURCES planner_select_test.cc
  DEPS rpn_eval_select rpn_envs_grid)
if(RPN_WITH_TORCH)
  rpn_add_test(eval_select_model_tests SOURCES planner_select_model_test.cc
    DEPS rpn_eval_select rpn_planning_learned rpn_models rpn_envs_grid rpn_test_support_torch)
endif()
