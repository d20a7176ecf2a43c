add_library(evorec_geometry kdtree.cpp grid_search.cpp closest_grid.cpp icp.cpp normals.cpp
            voxel.cpp pose_compare.cpp principal_axes.cpp)
target_link_libraries(evorec_geometry PUBLIC evorec_core PRIVATE nanoflann::nanoflann)
evorec_target(evorec_geometry)
