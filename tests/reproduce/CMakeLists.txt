if(RPN_WITH_TORCH)
  rpn_add_test(reproduce_tables_tests SOURCES tables_test.cc DEPS rpn_reproduce)
  # Runs the whole grid pipeline at the tiny scale seven times (~10 CPU-s), and build/rpn for the
  # error cases.
  rpn_add_test(reproduce_tests SOURCES reproduce_test.cc DEPS rpn_reproduce rpn_envs_grid
               rpn_test_support TIMEOUT 600 LABELS slow)
  # The ablation pipeline at the tiny scale twice (8 settings, 24 one-epoch trainings).
  rpn_add_test(reproduce_ablations_tests SOURCES ablations_test.cc
               DEPS rpn_reproduce rpn_envs_grid rpn_test_support TIMEOUT 600 LABELS slow)
  if(RPN_WITH_BULLET)
    # The kitchen pipeline at the tiny scale three times (48 stages; the motion-planned
    # evaluations dominate), and build/rpn for the checkpoint cross-checks.
    rpn_add_test(kitchen_reproduce_tests SOURCES kitchen_reproduce_test.cc
                 DEPS rpn_reproduce rpn_envs_grid rpn_envs_kitchen rpn_test_support TIMEOUT 900
                 LABELS slow)
  endif()
endif()
