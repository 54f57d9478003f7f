rpn_add_test(base_tests SOURCES rng_test.cc hash_test.cc files_test.cc stats_test.cc DEPS rpn_base)
