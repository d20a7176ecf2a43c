# evorec-soak: memory/fd growth over many recognitions in one process (tools/soak/soak.cpp).
# The full run (1000 per backend) is manual or a CI step; --quick is a ctest registered in
# tests/cli/CMakeLists.txt (tools/ is configured before enable_testing()).
if(TARGET evorec_recognize AND TARGET evorec_scene)
  # Built under the sanitizers only on request: no test runs it there (tests/cli/CMakeLists.txt).
  set(_exclude)
  if(EVOREC_SANITIZE)
    set(_exclude EXCLUDE_FROM_ALL)
  endif()
  add_executable(evorec-soak ${_exclude} soak.cpp)
  target_link_libraries(evorec-soak PRIVATE evorec_recognize evorec_scene evorec_io CLI11::CLI11)
  evorec_target(evorec-soak)
endif()
