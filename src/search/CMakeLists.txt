# evorec_search: the pose search (host loop over a fitness backend, or the device loop of
# src/resident where it is built), behind one interface and factory.
add_library(evorec_search host_search.cpp device_search.cpp)
target_link_libraries(evorec_search PUBLIC evorec_core evorec_fitness evorec_optim)
if(TARGET evorec_resident)
  target_link_libraries(evorec_search PUBLIC evorec_resident)  # device_search.h
  target_compile_definitions(evorec_search PRIVATE EVOREC_HAVE_RESIDENT=1)
endif()
evorec_target(evorec_search)
