if(TARGET evorec_baseline)
  # real_data_test.cpp reads PLY through PCL until evorec_io is linked here; it alone includes PCL.
  evorec_test(test_baseline SOURCES fpfh_test.cpp real_data_test.cpp LIBS evorec_baseline ${PCL_LIBRARIES})
  target_include_directories(test_baseline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(test_baseline PRIVATE ${PCL_DEFINITIONS})
endif()
