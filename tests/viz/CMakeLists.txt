rpn_add_test(viz_tests SOURCES png_test.cc gif_test.cc raster_test.cc DEPS rpn_viz)
