# End-to-end tests of the rpn binary (label slow: each rpn start costs ~2 s with libtorch).
rpn_add_test(cli_tests SOURCES cli_test.cc DEPS rpn_base rpn_test_support LABELS slow)
add_dependencies(cli_tests rpn)
rpn_add_test(cli_grid_tests SOURCES grid_cli_test.cc DEPS rpn_viz rpn_test_support LABELS slow)
add_dependencies(cli_grid_tests rpn)
rpn_add_test(browser_tests SOURCES browser_test.cc DEPS rpn_viz rpn_test_support
  LABELS browser slow)
add_dependencies(browser_tests rpn)
# The bad-input table (docs/cli.md "Exit codes"); edits checkpoints through the library.
if(RPN_WITH_TORCH)
  rpn_add_test(cli_bad_input_tests SOURCES bad_input_test.cc DEPS rpn_models rpn_test_support
    LABELS slow)
  add_dependencies(cli_bad_input_tests rpn)
endif()
