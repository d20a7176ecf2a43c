evorec_test(test_core SOURCES pose_test.cpp metrics_test.cpp cloud_test.cpp LIBS evorec_core)
