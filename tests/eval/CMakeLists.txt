# cmd_eval.cpp is compiled in here too so the `evorec eval` subcommand is tested through CLI11
# without the whole evorec binary.
evorec_test(test_eval SOURCES eval_test.cpp cmd_eval_test.cpp bop_metrics_test.cpp ${PROJECT_SOURCE_DIR}/src/cli/cmd_eval.cpp
            LIBS evorec_eval CLI11::CLI11)
