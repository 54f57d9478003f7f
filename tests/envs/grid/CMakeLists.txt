rpn_add_test(envs_grid_tests
  SOURCES world_test.cc features_test.cc controller_test.cc instance_test.cc env_test.cc
  DEPS rpn_envs_grid)
# The expert over 500 seeds per task against the reference's (docs/decisions.md G-12) (a few
# seconds).
rpn_add_test(envs_grid_expert_tests SOURCES expert_stats_test.cc DEPS rpn_envs_grid)
