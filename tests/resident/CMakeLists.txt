set(_sources resident_test.cpp scene_objective_test.cpp batch_test.cpp)
set(_libs evorec_resident evorec_fitness evorec_optim)
if(TARGET evorec_recognize)  # the recognizer's device_loop option
  list(APPEND _sources recognize_device_test.cpp)
  list(APPEND _libs evorec_recognize)
endif()
evorec_test(test_resident SOURCES ${_sources} LIBS ${_libs})
