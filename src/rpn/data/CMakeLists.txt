rpn_add_library(rpn_data
  SOURCES labels.cc recorder.cc dataset.cc dataset_schema.cc layout.cc hdf5_handles.cc
          dataset_writer.cc hdf5_reader.cc dataset_reader.cc generate.cc step_store.cc
  DEPS rpn_envs
  PRIVATE_DEPS HDF5::HDF5)
