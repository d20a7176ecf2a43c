if(TARGET evorec_baseline)
  evorec_test(test_baseline SOURCES fpfh_test.cpp LIBS evorec_baseline)
endif()
