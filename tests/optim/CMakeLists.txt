evorec_test(test_optim
  SOURCES philox_test.cpp encoding_test.cpp optimizer_test.cpp benchmark_test.cpp polish_test.cpp
  LIBS evorec_optim Random123::Random123)
