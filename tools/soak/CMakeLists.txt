# evorec-soak: memory/fd growth over many recognitions in one process (tools/soak/soak.cpp).
# The full run (1000 per backend) is manual or a CI step; --quick is a ctest registered in
# tests/cli/CMakeLists.txt (tools/ is configured before enable_testing()).
if(TARGET evorec_recognize AND TARGET evorec_scene)
  add_executable(evorec-soak soak.cpp)
  target_link_libraries(evorec-soak PRIVATE evorec_recognize evorec_scene evorec_io CLI11::CLI11)
  evorec_target(evorec-soak)
endif()
