rpn_add_library(rpn_viz
  SOURCES png.cc gif.cc gif_palette.cc raster.cc report.cc episode_viewer.cc
  DEPS rpn_base
  PRIVATE_DEPS PNG::PNG GIF::GIF ZLIB::ZLIB)
