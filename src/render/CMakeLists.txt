# The z-buffer rasterizer (cameras, meshes, point splats, depth images), pictures of results
# with labels through FreeType, and the HTML viewer: core and geometry, no PCL.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer.js EVOREC_VIEWER_JS)
configure_file(viewer_js.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_js.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS viewer.js)

add_library(evorec_render camera.cpp raster.cpp text.cpp picture.cpp html_viewer.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/viewer_js.cpp)
target_link_libraries(evorec_render PUBLIC evorec_core PRIVATE evorec_geometry
                      nlohmann_json::nlohmann_json)
if(EVOREC_HAVE_FREETYPE)
  target_link_libraries(evorec_render PRIVATE Freetype::Freetype)
  target_compile_definitions(evorec_render PRIVATE EVOREC_HAVE_FREETYPE)
endif()
evorec_target(evorec_render)
