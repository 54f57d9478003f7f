rpn_add_library(rpn_planning
  SOURCES serialize.cc planner.cc ground_truth_oracle.cc
  DEPS rpn_symbolic rpn_graph rpn_envs)
