rpn_add_library(rpn_data
  SOURCES labels.cc recorder.cc dataset.cc generate.cc step_store.cc
  DEPS rpn_envs
  PRIVATE_DEPS HDF5::HDF5)
