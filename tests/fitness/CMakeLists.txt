evorec_test(test_fitness SOURCES fitness_test.cpp LIBS evorec_fitness)
