# End-to-end tests of the binaries (bad-inputs.md through the real command lines).
evorec_test(cli_end_to_end_test
  SOURCES cli_test_util.cpp cli_fixture.cpp recognize_cli_test.cpp info_eval_cli_test.cpp
          scene_detect_cli_test.cpp
  LIBS evorec_io evorec_core nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(cli_end_to_end_test PRIVATE
  EVOREC_BIN="$<TARGET_FILE:evorec>" EVOREC_SCENE_BIN="$<TARGET_FILE:evorec-scene>")
add_dependencies(cli_end_to_end_test evorec evorec-scene)

# The quick soak (tools/soak): 100 recognitions per backend, no memory or fd growth.
if(TARGET evorec-soak)
  add_test(NAME soak_quick COMMAND evorec-soak --quick)
  set_tests_properties(soak_quick PROPERTIES TIMEOUT 300 LABELS "soak")
endif()
