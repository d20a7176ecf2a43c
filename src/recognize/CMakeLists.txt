add_library(evorec_recognize recognizer.cpp refine.cpp multistart.cpp)
# The search (host or device loop) comes through evorec_search: no #ifdef here.
target_link_libraries(evorec_recognize PUBLIC evorec_core evorec_geometry evorec_io evorec_fitness
                      evorec_optim evorec_search)
evorec_target(evorec_recognize)
