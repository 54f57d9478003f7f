# Tests of the env module (run_expert, draw_solvable on the toy env), then one subdirectory per
# domain.
rpn_add_test(envs_tests SOURCES expert_test.cc DEPS rpn_envs rpn_test_support)
add_subdirectory(grid)
if(RPN_WITH_BULLET)
  add_subdirectory(kitchen)
endif()
