# evorec_resident: the device-resident search (CUDA and OpenCL engines over kernels_cl/search.cl),
# each on a fitness backend of its API.
add_library(evorec_resident engine.cpp engine_base.cpp)
target_link_libraries(evorec_resident PUBLIC evorec_core evorec_optim evorec_fitness)
target_include_directories(evorec_resident PRIVATE ${PROJECT_SOURCE_DIR}/kernels_cl)

if(EVOREC_HAVE_OPENCL)
  set(_cl ${PROJECT_SOURCE_DIR}/kernels_cl)
  set(_cl_sources ${_cl}/compat_opencl.h ${_cl}/abi.h ${_cl}/fitness_math.h ${_cl}/chunk.h ${_cl}/optim_math.h ${_cl}/search.cl)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated/search_source.h)
  string(REPLACE ";" "|" _cl_list "${_cl_sources}")
  add_custom_command(OUTPUT ${_gen}
    COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} "-DSOURCES=${_cl_list}" -DNAME=evorec::resident::kSearchSource -P ${PROJECT_SOURCE_DIR}/cmake/EmbedSources.cmake
    DEPENDS ${_cl_sources} ${PROJECT_SOURCE_DIR}/cmake/EmbedSources.cmake
    COMMENT "Embedding the device-loop OpenCL sources" VERBATIM)
  target_sources(evorec_resident PRIVATE opencl_engine.cpp ${_gen})
  target_include_directories(evorec_resident PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
endif()

if(EVOREC_HAVE_CUDA)
  set(_cu ${PROJECT_SOURCE_DIR}/kernels_cuda/search.cu)
  target_sources(evorec_resident PRIVATE cuda_engine.cpp ${_cu})
  target_include_directories(evorec_resident PRIVATE ${PROJECT_SOURCE_DIR}/kernels_cuda)
  set_source_files_properties(${_cu} PROPERTIES
    OBJECT_DEPENDS "${PROJECT_SOURCE_DIR}/kernels_cl/search.cl;${PROJECT_SOURCE_DIR}/kernels_cl/chunk.h;${PROJECT_SOURCE_DIR}/kernels_cl/optim_math.h;${PROJECT_SOURCE_DIR}/kernels_cl/fitness_math.h;${PROJECT_SOURCE_DIR}/kernels_cl/abi.h")
  # no FMA contraction: the update arithmetic then rounds exactly like the host loop's
  set_source_files_properties(${_cu} PROPERTIES COMPILE_OPTIONS "-fmad=false;-lineinfo;-Xptxas=-v")
endif()
evorec_target(evorec_resident)
