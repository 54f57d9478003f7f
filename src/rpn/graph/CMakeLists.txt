rpn_add_library(rpn_graph
  SOURCES digraph.cc
  DEPS rpn_base)
