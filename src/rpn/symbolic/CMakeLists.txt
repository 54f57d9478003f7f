rpn_add_library(rpn_symbolic
  SOURCES domain.cc goal.cc goal_text.cc
  DEPS rpn_base)
