rpn_add_library(rpn_envs
  SOURCES task_registry.cc
  DEPS rpn_symbolic)
