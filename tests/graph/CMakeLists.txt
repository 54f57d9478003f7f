rpn_add_test(graph_tests SOURCES digraph_test.cc digraph_property_test.cc DEPS rpn_graph)
rpn_add_test(astar_tests SOURCES astar_test.cc DEPS rpn_base)
