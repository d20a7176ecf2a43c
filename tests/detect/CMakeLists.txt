set(_detect_tests preprocess_test.cpp grid_index_test.cpp)
if(TARGET evorec_io AND TARGET evorec_fitness AND TARGET evorec_optim AND TARGET evorec_search
   AND TARGET evorec_scene
   AND EXISTS ${PROJECT_SOURCE_DIR}/src/detect/detector.cpp)
  list(APPEND _detect_tests detector_test.cpp detect_device_test.cpp real_data_test.cpp verify_test.cpp
       refine_test.cpp propose_test.cpp compete_test.cpp)
  # The recall/precision/time experiment (not a test): build it with --target detect_experiment.
  add_executable(detect_experiment EXCLUDE_FROM_ALL detect_experiment.cpp)
  target_link_libraries(detect_experiment PRIVATE evorec_detect evorec_scene)
  evorec_target(detect_experiment)
  # Verification of the truth poses of make_piles.sh scans (not a test).
  add_executable(verify_probe EXCLUDE_FROM_ALL verify_probe.cpp)
  target_link_libraries(verify_probe PRIVATE evorec_detect evorec_scene)
  evorec_target(verify_probe)
  # How refinement ranks the turns of true poses on a pile scan (a diagnostic, not a test).
  add_executable(turn_probe EXCLUDE_FROM_ALL turn_probe.cpp)
  target_link_libraries(turn_probe PRIVATE evorec_detect evorec_scene)
  evorec_target(turn_probe)
  if(TARGET evorec_baseline)
    target_link_libraries(detect_experiment PRIVATE evorec_baseline)  # METHODS=fpfh
  endif()
endif()
evorec_test(test_detect SOURCES ${_detect_tests} LIBS evorec_detect $<TARGET_NAME_IF_EXISTS:evorec_scene>)
# The quick detect table of evorec-bench (tools/bench/bench_detect.cpp): a child process per
# row, and a cuda row that must print 'unavailable' cleanly where there is no CUDA (a row that
# fails otherwise makes it exit non-zero).
if(TARGET evorec-bench AND TARGET evorec_detect AND TARGET evorec_scene
   AND EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/bench_detect.cpp)
  add_test(NAME bench_detect_quick COMMAND evorec-bench --quick detect --backends cpu,cuda)
  set_tests_properties(bench_detect_quick PROPERTIES TIMEOUT 300)
endif()
