rpn_add_test(kitchen_tests
  SOURCES task_spec_test.cc collision_world_test.cc env_test.cc render_test.cc motion_test.cc
  DEPS rpn_envs_kitchen)
# End to end through build/rpn (render, generate --teleport, errors).
rpn_add_test(kitchen_cli_tests SOURCES kitchen_cli_test.cc
  DEPS rpn_data rpn_viz rpn_base rpn_test_support LABELS slow)
add_dependencies(kitchen_cli_tests rpn)
