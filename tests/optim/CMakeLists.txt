evorec_test(test_optim
  SOURCES philox_test.cpp encoding_test.cpp optimizer_test.cpp benchmark_test.cpp polish_test.cpp
  LIBS evorec_optim Random123::Random123)
# optim_math.h as OpenCL C against the host loop (skips without an OpenCL device).
if(EVOREC_HAVE_OPENCL)
  evorec_test(test_optim_opencl SOURCES opencl_parity_test.cpp LIBS evorec_optim OpenCL::OpenCL)
endif()
