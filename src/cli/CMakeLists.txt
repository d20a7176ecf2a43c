add_library(evorec_cli_common result_json.cpp options.cpp cloud_checks.cpp bop_input.cpp)
target_link_libraries(evorec_cli_common PUBLIC evorec_core evorec_io evorec_fitness
                      nlohmann_json::nlohmann_json CLI11::CLI11)
evorec_target(evorec_cli_common)

# recognize and detect without their files: shared by the binary and the Python package.
add_library(evorec_cli_run recognize_run.cpp detect_run.cpp)
target_link_libraries(evorec_cli_run PUBLIC evorec_cli_common evorec_recognize evorec_detect)
if(TARGET evorec_baseline)
  target_link_libraries(evorec_cli_run PUBLIC evorec_baseline)
  target_compile_definitions(evorec_cli_run PRIVATE EVOREC_HAVE_BASELINE)
endif()
evorec_target(evorec_cli_run)

add_executable(evorec main.cpp cmd_devices.cpp cmd_recognize.cpp recognize_many.cpp cmd_info.cpp
                      cmd_eval.cpp
                      cmd_detect.cpp cmd_render.cpp cmd_batch.cpp)
target_link_libraries(evorec PRIVATE evorec_cli_run evorec_eval evorec_render)
evorec_target(evorec)
