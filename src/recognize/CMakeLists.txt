add_library(evorec_recognize recognizer.cpp icp.cpp closest_grid.cpp)
target_link_libraries(evorec_recognize PUBLIC evorec_core evorec_io evorec_fitness evorec_optim)
evorec_target(evorec_recognize)
# The device loop (RecognizerOptions::device_loop), when the resident layer is built.
if(TARGET evorec_resident)
  target_link_libraries(evorec_recognize PUBLIC evorec_resident)
  target_compile_definitions(evorec_recognize PRIVATE EVOREC_HAVE_RESIDENT=1)
endif()
