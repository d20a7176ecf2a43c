# evorec-experiments (the paper's experiments as CSV) and its --quick run as a test that also
# renders the report through report.py.
# It needs the recognizer and the scene generator (as evorec-bench's tables check for theirs).
if(NOT (TARGET evorec_recognize AND TARGET evorec_scene))
  return()
endif()
add_executable(evorec-experiments main.cpp runner.cpp timing.cpp)
target_link_libraries(evorec-experiments PRIVATE evorec_recognize evorec_scene evorec_eval evorec_io
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
if(TARGET evorec_baseline)
  target_link_libraries(evorec-experiments PRIVATE evorec_baseline)
  target_compile_definitions(evorec-experiments PRIVATE EVOREC_HAVE_PCL=1)
endif()
evorec_target(evorec-experiments)

# tools/ is added before the top level calls enable_testing(), so a test added here would be
# dropped: defer the add_test to the end of the top-level directory instead (deferred calls
# expand variables late, so the paths travel in a global property).
set_property(GLOBAL PROPERTY EVOREC_EXPERIMENTS_DIRS ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
function(evorec_experiments_add_quick_test)
  get_property(dirs GLOBAL PROPERTY EVOREC_EXPERIMENTS_DIRS)
  list(GET dirs 0 src)
  list(GET dirs 1 bin)
  add_test(NAME experiments_quick
           COMMAND bash ${src}/quick_check.sh $<TARGET_FILE:evorec-experiments> ${bin}/quick)
  # A hang guard: 14 s in the release suite, but 112 s under ASan in CI (2026-12-16) and over
  # 120 s there whenever the machine is loaded.
  set_tests_properties(experiments_quick PROPERTIES TIMEOUT 600)
endfunction()
if(EVOREC_TESTS)
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL evorec_experiments_add_quick_test)
endif()
