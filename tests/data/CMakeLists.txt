# Tests of the data module.
rpn_add_test(labels_tests SOURCES labels_test.cc DEPS rpn_data rpn_test_support)
rpn_add_test(dataset_tests SOURCES dataset_test.cc step_store_test.cc DEPS rpn_data rpn_test_support)
# Edits files through HDF5 to check that the schema table drives both the writer and the reader.
rpn_add_test(dataset_schema_tests SOURCES dataset_schema_test.cc DEPS rpn_data rpn_test_support
  HDF5::HDF5)
rpn_add_test(generate_tests SOURCES generate_test.cc DEPS rpn_data rpn_test_support)
rpn_add_test(grid_labels_tests SOURCES grid_labels_test.cc DEPS rpn_data rpn_envs_grid)
# `rpn generate` end to end (three generation runs of the binary).
rpn_add_test(cli_generate_tests SOURCES cli_generate_test.cc DEPS rpn_data rpn_test_support
  LABELS slow)
add_dependencies(cli_generate_tests rpn)
rpn_add_test(grid_generate_pin_tests SOURCES grid_generate_pin_test.cc DEPS rpn_data rpn_envs_grid)
