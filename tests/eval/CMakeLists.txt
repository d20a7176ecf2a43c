# cmd_eval.cpp is compiled in here too so the `evorec eval` subcommand is tested through CLI11
# without the whole evorec binary.
evorec_test(test_eval SOURCES eval_test.cpp cmd_eval_test.cpp target_view_test.cpp ${PROJECT_SOURCE_DIR}/src/cli/cmd_eval.cpp
            LIBS evorec_eval CLI11::CLI11)
if(EVOREC_HAVE_PNG)  # the BOP cases write depth PNGs
  target_sources(test_eval PRIVATE bop_metrics_test.cpp)
endif()
