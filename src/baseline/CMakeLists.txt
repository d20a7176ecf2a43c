# The FPFH baseline exists only where PCL was found; fpfh.cpp is its one PCL translation unit.
if(EVOREC_HAVE_PCL)
  add_library(evorec_baseline fpfh.cpp)
  target_link_libraries(evorec_baseline PUBLIC evorec_core PRIVATE ${PCL_LIBRARIES})
  # PCL headers are third-party: SYSTEM keeps their warnings out of ours.
  target_include_directories(evorec_baseline SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(evorec_baseline PRIVATE ${PCL_DEFINITIONS})
  find_package(OpenMP QUIET COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(evorec_baseline PRIVATE OpenMP::OpenMP_CXX)
  endif()
  evorec_target(evorec_baseline)
  # GCC 12 flags Eigen packet loads inlined into PCL's SVD estimator (a known false positive).
  target_compile_options(evorec_baseline PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds>)
endif()
