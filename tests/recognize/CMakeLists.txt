evorec_test(test_recognize SOURCES recognizer_test.cpp LIBS evorec_recognize)
