rpn_add_library(rpn_viz
  SOURCES png.cc gif.cc raster.cc report.cc episode_viewer.cc
  DEPS rpn_base
  PRIVATE_DEPS PNG::PNG ZLIB::ZLIB)
