evorec_test(test_render SOURCES raster_test.cpp LIBS evorec_render evorec_geometry)
