rpn_add_test(models_tests SOURCES modules_test.cc batch_test.cc checkpoint_test.cc
  DEPS rpn_models rpn_test_support)
