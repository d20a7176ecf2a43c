# evorec_detect: scene preprocessing and the multi-object, multi-instance detector.
set(_detect_sources grid_index.cpp preprocess.cpp range_image.cpp)
set(_detect_libs evorec_core evorec_geometry)
# The detector needs the io, fitness and optim layers; until they exist only the
# preprocessing part is built, so the tree keeps compiling while the layers land.
if(TARGET evorec_io AND TARGET evorec_fitness AND TARGET evorec_optim AND TARGET evorec_search
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/detector.cpp)
  list(APPEND _detect_sources options.cpp prepare_scene.cpp prepare_models.cpp propose.cpp swarm_search.cpp refine.cpp
       verify.cpp continuation.cpp select.cpp compete.cpp detector.cpp labels.cpp)
  list(APPEND _detect_libs evorec_io evorec_fitness evorec_optim evorec_search)
endif()
add_library(evorec_detect ${_detect_sources})
target_link_libraries(evorec_detect PUBLIC ${_detect_libs})
evorec_target(evorec_detect)
