# The FPFH baseline exists only where PCL was found; fpfh.cpp and fpfh_detect.cpp are its PCL
# translation units (pcl_features.h is their shared internal header).
if(EVOREC_HAVE_PCL)
  set(_baseline_sources fpfh.cpp)
  # The scene-detector baseline feeds evorec detect's verification: only with the detect layer.
  set(_baseline_detect OFF)
  if(NOT "detect" IN_LIST EVOREC_SKIP_LAYERS AND EXISTS ${PROJECT_SOURCE_DIR}/src/detect/detector.cpp)
    set(_baseline_detect ON)
    list(APPEND _baseline_sources fpfh_detect.cpp)
  endif()
  add_library(evorec_baseline ${_baseline_sources})
  target_link_libraries(evorec_baseline PUBLIC evorec_core evorec_geometry PRIVATE ${PCL_LIBRARIES})
  if(_baseline_detect)
    target_link_libraries(evorec_baseline PUBLIC evorec_detect)
    target_compile_definitions(evorec_baseline PUBLIC EVOREC_HAVE_FPFH_DETECT=1)
  endif()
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
