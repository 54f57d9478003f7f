rpn_add_test(reproduce_report_tests SOURCES report_test.cc DEPS rpn_viz)
if(RPN_WITH_TORCH)
  rpn_add_test(reproduce_tables_tests SOURCES tables_test.cc DEPS rpn_reproduce)
  # Runs the whole grid pipeline at the tiny scale seven times (~10 CPU-s), and build/rpn for the
  # error cases.
  rpn_add_test(reproduce_tests SOURCES reproduce_test.cc DEPS rpn_reproduce rpn_envs_grid
               TIMEOUT 600)
  # The ablation pipeline at the tiny scale twice (8 settings, 24 one-epoch trainings).
  rpn_add_test(reproduce_ablations_tests SOURCES ablations_test.cc
               DEPS rpn_reproduce rpn_envs_grid TIMEOUT 600)
  if(RPN_WITH_BULLET)
    # The kitchen pipeline at the tiny scale three times (48 stages; the motion-planned
    # evaluations dominate), and build/rpn for the checkpoint cross-checks.
    rpn_add_test(kitchen_reproduce_tests SOURCES kitchen_reproduce_test.cc
                 DEPS rpn_reproduce rpn_envs_grid rpn_envs_kitchen TIMEOUT 900)
  endif()
endif()
