set(_detect_tests preprocess_test.cpp grid_index_test.cpp)
if(TARGET evorec_io AND TARGET evorec_fitness AND TARGET evorec_optim
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/detector_test.cpp)
  list(APPEND _detect_tests detector_test.cpp)
endif()
evorec_test(test_detect SOURCES ${_detect_tests} LIBS evorec_detect)
