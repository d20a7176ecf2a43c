set(_scene_sources mesh_builder.cpp models.cpp sampling.cpp sensor.cpp degrade.cpp scene_common.cpp
    ray_cut.cpp target.cpp clutter.cpp load.cpp)
# Piles need Bullet (Debian's libbullet-dev) for the rigid-body settling.
if(EVOREC_HAVE_BULLET)
  list(APPEND _scene_sources physics.cpp raycast.cpp scanner.cpp depth_camera.cpp pile.cpp
       pile_truth.cpp)
endif()
add_library(evorec_scene ${_scene_sources})
target_link_libraries(evorec_scene PUBLIC evorec_core evorec_geometry evorec_io nlohmann_json::nlohmann_json)
if(EVOREC_HAVE_BULLET)
  target_include_directories(evorec_scene SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(evorec_scene PRIVATE ${BULLET_LIBRARIES})
  target_compile_definitions(evorec_scene PUBLIC EVOREC_HAVE_BULLET=1)
endif()
evorec_target(evorec_scene)
