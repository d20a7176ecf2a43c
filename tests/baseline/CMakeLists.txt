if(TARGET evorec_baseline)
  evorec_test(test_baseline SOURCES fpfh_test.cpp bounded_search_test.cpp real_data_test.cpp
              LIBS evorec_baseline evorec_io ${PCL_LIBRARIES})
  # bounded_search_test.cpp includes the baseline's internal PCL header.
  target_include_directories(test_baseline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(test_baseline PRIVATE ${PCL_DEFINITIONS})
  if(TARGET evorec_scene AND NOT "detect" IN_LIST EVOREC_SKIP_LAYERS
     AND EXISTS ${PROJECT_SOURCE_DIR}/src/detect/detector.cpp)
    evorec_test(test_baseline_detect SOURCES fpfh_detect_test.cpp LIBS evorec_baseline evorec_scene)
  endif()
endif()
