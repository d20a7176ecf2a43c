evorec_test(test_core SOURCES pose_test.cpp metrics_test.cpp cloud_test.cpp LIBS evorec_core)
# Forks children that install the signal handlers: its own binary.
evorec_test(test_interrupt SOURCES interrupt_test.cpp LIBS evorec_core)
