# evorec_fitness: the backend interface, the C++ backend, and the OpenCL / CUDA backends (on
# src/device) when their SDKs were found (compile definitions EVOREC_HAVE_OPENCL / EVOREC_HAVE_CUDA).
add_library(evorec_fitness backend.cpp backend_base.cpp layout.cpp field_builder.cpp cpu_backend.cpp
            cpu_field_avx2.cpp grid_icp.cpp)
target_include_directories(evorec_fitness PUBLIC ${PROJECT_SOURCE_DIR}/kernels_cl)
target_link_libraries(evorec_fitness PUBLIC evorec_core evorec_device evorec_geometry)

if(EVOREC_HAVE_OPENCL)
  set(_cl ${PROJECT_SOURCE_DIR}/kernels_cl)
  set(_cl_sources ${_cl}/compat_opencl.h ${_cl}/abi.h ${_cl}/fitness_math.h ${_cl}/chunk.h ${_cl}/fitness.cl
      ${_cl}/icp_math.h ${_cl}/icp.cl)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated/opencl_source.h)
  string(REPLACE ";" "|" _cl_list "${_cl_sources}")
  add_custom_command(OUTPUT ${_gen}
    COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} "-DSOURCES=${_cl_list}" -DNAME=evorec::fitness::kOpenClSource -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSources.cmake
    DEPENDS ${_cl_sources} ${PROJECT_SOURCE_DIR}/cmake/EmbedSources.cmake
    COMMENT "Embedding the OpenCL kernel sources" VERBATIM)
  target_sources(evorec_fitness PRIVATE opencl_backend.cpp ${_gen})
  target_include_directories(evorec_fitness PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(evorec_fitness PUBLIC EVOREC_HAVE_OPENCL=1)
endif()

if(EVOREC_HAVE_CUDA)
  target_sources(evorec_fitness PRIVATE cuda_backend.cpp ${PROJECT_SOURCE_DIR}/kernels_cuda/fitness.cu
                 ${PROJECT_SOURCE_DIR}/kernels_cuda/icp.cu)
  target_include_directories(evorec_fitness PRIVATE ${PROJECT_SOURCE_DIR}/kernels_cuda)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/kernels_cuda/fitness.cu PROPERTIES OBJECT_DEPENDS "${PROJECT_SOURCE_DIR}/kernels_cl/fitness.cl;${PROJECT_SOURCE_DIR}/kernels_cl/chunk.h;${PROJECT_SOURCE_DIR}/kernels_cl/fitness_math.h;${PROJECT_SOURCE_DIR}/kernels_cl/abi.h")
  set_source_files_properties(${PROJECT_SOURCE_DIR}/kernels_cuda/icp.cu PROPERTIES OBJECT_DEPENDS "${PROJECT_SOURCE_DIR}/kernels_cl/icp.cl;${PROJECT_SOURCE_DIR}/kernels_cl/icp_math.h;${PROJECT_SOURCE_DIR}/kernels_cl/chunk.h;${PROJECT_SOURCE_DIR}/kernels_cl/abi.h")
  target_compile_definitions(evorec_fitness PUBLIC EVOREC_HAVE_CUDA=1)
  target_compile_options(evorec_fitness PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo -Xptxas=-v>)
endif()
evorec_target(evorec_fitness)
