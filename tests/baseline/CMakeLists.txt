if(TARGET evorec_baseline)
  evorec_test(test_baseline SOURCES fpfh_test.cpp real_data_test.cpp LIBS evorec_baseline evorec_io)
  if(TARGET evorec_scene AND NOT "detect" IN_LIST EVOREC_SKIP_LAYERS
     AND EXISTS ${PROJECT_SOURCE_DIR}/src/detect/detector.cpp)
    evorec_test(test_baseline_detect SOURCES fpfh_detect_test.cpp LIBS evorec_baseline evorec_scene)
  endif()
endif()
