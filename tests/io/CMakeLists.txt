evorec_test(test_io SOURCES round_trip_test.cpp real_data_test.cpp bad_input_test.cpp mesh_normals_test.cpp model_db_test.cpp LIBS evorec_io)
