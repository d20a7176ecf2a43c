evorec_test(test_search SOURCES pose_search_test.cpp LIBS evorec_search)
