rpn_add_test(train_tests SOURCES flat_adam_test.cc trainer_test.cc crop_table_test.cc
  DEPS rpn_train rpn_test_support)
rpn_add_test(train_grid_tests SOURCES grid_training_test.cc DEPS rpn_train rpn_envs_grid rpn_data)
# Runs build/rpn (built as part of the project).
rpn_add_test(train_cli_tests SOURCES train_cli_test.cc DEPS rpn_models rpn_test_support LABELS slow)
