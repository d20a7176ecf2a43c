add_library(evorec_core cloud.cpp pose.cpp metrics.cpp log.cpp fault.cpp interrupt.cpp)
target_include_directories(evorec_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(evorec_core PUBLIC Eigen3::Eigen Threads::Threads)
evorec_target(evorec_core)
