rpn_add_library(rpn_symbolic
  SOURCES domain.cc goal.cc goal_text.cc regression.cc
  DEPS rpn_base)
