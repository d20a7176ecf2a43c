# The z-buffer rasterizer (cameras, meshes, point splats, depth images): core only, no PCL.
add_library(evorec_render camera.cpp raster.cpp)
target_link_libraries(evorec_render PUBLIC evorec_core)
evorec_target(evorec_render)
