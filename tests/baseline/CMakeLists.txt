if(TARGET evorec_baseline)
  evorec_test(test_baseline SOURCES fpfh_test.cpp real_data_test.cpp LIBS evorec_baseline evorec_io)
endif()
