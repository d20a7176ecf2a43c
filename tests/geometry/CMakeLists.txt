evorec_test(test_geometry SOURCES neighbours_test.cpp icp_test.cpp shapes_test.cpp normals_test.cpp
            closest_grid_test.cpp
            ray_triangle_test.cpp LIBS evorec_geometry)
