evorec_test(test_fitness SOURCES fitness_test.cpp LIBS evorec_fitness)
# Fault injection needs its own processes: EVOREC_FAULT is read once, at the first FaultHit.
evorec_test(test_fitness_fault_build SOURCES fault_build_test.cpp LIBS evorec_fitness)
evorec_test(test_fitness_fault_batch SOURCES fault_batch_test.cpp LIBS evorec_fitness)
# The distance field against brute force (src/fitness/field_builder.cpp on the geometry kd-tree).
evorec_test(test_fitness_field SOURCES field_builder_test.cpp LIBS evorec_fitness evorec_geometry)
# The batched grid ICP: its math, the CPU reference, every device backend against it.
evorec_test(test_fitness_grid_icp SOURCES grid_icp_test.cpp LIBS evorec_fitness evorec_geometry)
