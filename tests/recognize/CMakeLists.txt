evorec_test(test_recognize SOURCES recognizer_test.cpp multistart_test.cpp view_test.cpp LIBS evorec_recognize)
# Real scans under ../shared/data (skipped when absent).
evorec_test(test_recognize_real SOURCES real_scans_test.cpp LIBS evorec_recognize)
