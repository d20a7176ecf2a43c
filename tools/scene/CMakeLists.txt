# evorec-scene needs the scene generator layer.
if(NOT TARGET evorec_scene)
  return()
endif()
add_executable(evorec-scene main.cpp)
target_link_libraries(evorec-scene PRIVATE evorec_scene evorec_io CLI11::CLI11)
evorec_target(evorec-scene)
