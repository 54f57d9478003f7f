rpn_add_test(viz_tests SOURCES png_test.cc gif_test.cc raster_test.cc report_test.cc
  DEPS rpn_viz rpn_test_support)
