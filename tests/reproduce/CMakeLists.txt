rpn_add_test(reproduce_report_tests SOURCES report_test.cc DEPS rpn_viz)
if(RPN_WITH_TORCH)
  rpn_add_test(reproduce_tables_tests SOURCES tables_test.cc DEPS rpn_reproduce)
  # Runs the whole pipeline at the tiny scale four times (~5 CPU-s), and build/rpn for the
  # error cases.
  rpn_add_test(reproduce_tests SOURCES reproduce_test.cc DEPS rpn_reproduce rpn_envs_grid
               TIMEOUT 600)
endif()
