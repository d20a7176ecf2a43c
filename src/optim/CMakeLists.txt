add_library(evorec_optim optimizer.cpp polish.cpp batch.cpp encoding.cpp)
# The project root is public so that kernels_cl/optim_math.h is reachable by the same path
# from host code and tests.
target_include_directories(evorec_optim PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_link_libraries(evorec_optim PUBLIC evorec_core PRIVATE Random123::Random123)
evorec_target(evorec_optim)
