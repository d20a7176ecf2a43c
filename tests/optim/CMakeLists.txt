evorec_test(test_optim
  SOURCES philox_test.cpp encoding_test.cpp optimizer_test.cpp benchmark_test.cpp polish_test.cpp
  LIBS evorec_optim Random123::Random123)
# optim_math.h as OpenCL C against the host loop (skips without an OpenCL device).
if(EVOREC_HAVE_OPENCL)
  evorec_test(test_optim_opencl SOURCES opencl_parity_test.cpp LIBS evorec_optim evorec_device)
endif()
# optim_math.h through nvcc against the host loop (skips without a GPU). The double kernels
# are built without FMA contraction so they round exactly like the host.
if(EVOREC_HAVE_CUDA)
  evorec_test(test_optim_cuda SOURCES cuda_parity_test.cpp cuda_parity_double.cu cuda_parity_float.cu
    LIBS evorec_optim CUDA::cudart_static)
  set_source_files_properties(cuda_parity_double.cu PROPERTIES COMPILE_OPTIONS "-fmad=false")
  target_include_directories(test_optim_cuda PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
