rpn_add_test(symbolic_tests SOURCES domain_test.cc goal_test.cc goal_text_test.cc regression_test.cc
  DEPS rpn_symbolic rpn_test_support)
