rpn_add_library(rpn_envs
  SOURCES task_registry.cc expert.cc
  DEPS rpn_symbolic)
