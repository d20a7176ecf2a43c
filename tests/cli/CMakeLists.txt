# End-to-end tests of the binaries (bad-inputs.md through the real command lines).
evorec_test(cli_end_to_end_test
  SOURCES cli_test_util.cpp cli_fixture.cpp recognize_cli_test.cpp info_eval_cli_test.cpp
          scene_detect_cli_test.cpp outputs_cli_test.cpp streams_cli_test.cpp
          limits_cli_test.cpp budget_cli_test.cpp batch_cli_test.cpp
          recognize_many_cli_test.cpp threads_cli_test.cpp
  LIBS evorec_io evorec_core nlohmann_json::nlohmann_json Eigen3::Eigen)
if(EVOREC_HAVE_PNG)  # render's pictures and BOP's depth images are PNGs
  target_sources(cli_end_to_end_test PRIVATE render_cli_test.cpp bop_cli_test.cpp)
  target_link_libraries(cli_end_to_end_test PRIVATE PNG::PNG)
  target_compile_definitions(cli_end_to_end_test PRIVATE EVOREC_TEST_HAVE_PNG)
endif()
target_compile_definitions(cli_end_to_end_test PRIVATE
  EVOREC_BIN="$<TARGET_FILE:evorec>" EVOREC_SCENE_BIN="$<TARGET_FILE:evorec-scene>")
add_dependencies(cli_end_to_end_test evorec evorec-scene)

# The quick soak (tools/soak): 80 recognitions per backend, no memory or fd growth. Not under
# the sanitizers: ASan's quarantine keeps freed blocks resident (+78 MB RSS in 50 recognitions),
# so RSS says nothing there; LeakSanitizer covers leaks in that build.
if(TARGET evorec-soak AND NOT EVOREC_SANITIZE)
  add_test(NAME soak_quick COMMAND evorec-soak --quick)
  set_tests_properties(soak_quick PROPERTIES TIMEOUT 300 LABELS "soak")
  # One backend for every rebuilt database, its references released in between: no growth.
  add_test(NAME soak_quick_reuse_backend COMMAND evorec-soak --quick --reuse-backend)
  set_tests_properties(soak_quick_reuse_backend PROPERTIES TIMEOUT 300 LABELS "soak")
endif()
