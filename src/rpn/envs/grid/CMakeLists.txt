rpn_add_library(rpn_envs_grid
  SOURCES world.cc domains.cc instance.cc features.cc controller.cc grid_env.cc grid_tasks.cc
  DEPS rpn_envs)
