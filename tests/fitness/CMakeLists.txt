evorec_test(test_fitness SOURCES fitness_test.cpp LIBS evorec_fitness)
# Fault injection needs its own processes: EVOREC_FAULT is read once, at the first FaultHit.
evorec_test(test_fitness_fault_build SOURCES fault_build_test.cpp LIBS evorec_fitness)
evorec_test(test_fitness_fault_batch SOURCES fault_batch_test.cpp LIBS evorec_fitness)
# The distance field against brute force (src/fitness/field_builder.cpp on the geometry kd-tree).
evorec_test(test_fitness_field SOURCES field_builder_test.cpp LIBS evorec_fitness evorec_geometry)
